//! Floor plans for [`radio_map`](crate::radio_map): the walls and obstacles of a triangle
//! mesh cut by a horizontal plane.
//!
//! Each triangle that crosses the plane z = `z_m` contributes the segment where the plane
//! cuts it: with signed heights d_i = z_i - z_m, a crossing edge (d_i d_j < 0) is cut at
//! v_i + (v_j - v_i) d_i / (d_i - d_j), and a vertex on the plane (d_i = 0) is a cut point
//! itself. Triangles with fewer than two distinct cut points (entirely above or below,
//! touching at one vertex, or lying in the plane, as floors and ceilings do) and triangles
//! with non-finite coordinates contribute nothing.

/// A segment of the cut, in metres, with the index of the triangle it came from (so the
/// caller can colour it by the triangle's material or object).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CutSegment {
    /// Index of the triangle in the input order.
    pub triangle: usize,
    /// First end point `[x_m, y_m]`.
    pub a_m: [f64; 2],
    /// Second end point `[x_m, y_m]`.
    pub b_m: [f64; 2],
}

/// The cut of a triangle mesh by the plane z = `z_m` (see the module docs). Vertices are
/// `[x, y, z]` in metres.
pub fn slice_at_height<I>(triangles: I, z_m: f64) -> Vec<CutSegment>
where
    I: IntoIterator<Item = [[f64; 3]; 3]>,
{
    let mut out = Vec::new();
    for (index, t) in triangles.into_iter().enumerate() {
        if !t.iter().flatten().all(|v| v.is_finite()) || !z_m.is_finite() {
            continue;
        }
        let d = [t[0][2] - z_m, t[1][2] - z_m, t[2][2] - z_m];
        if d.iter().all(|&x| x == 0.0) {
            continue;
        }
        let mut points: Vec<[f64; 2]> = Vec::with_capacity(3);
        let mut add = |p: [f64; 2]| {
            if !points.contains(&p) {
                points.push(p);
            }
        };
        for i in 0..3 {
            let j = (i + 1) % 3;
            if d[i] == 0.0 {
                add([t[i][0], t[i][1]]);
            }
            if d[i] * d[j] < 0.0 {
                let s = d[i] / (d[i] - d[j]);
                add([
                    t[i][0] + (t[j][0] - t[i][0]) * s,
                    t[i][1] + (t[j][1] - t[i][1]) * s,
                ]);
            }
        }
        if points.len() == 2 {
            out.push(CutSegment {
                triangle: index,
                a_m: points[0],
                b_m: points[1],
            });
        }
    }
    out
}
