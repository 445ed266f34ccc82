//! Pattern tables: complex `(C_theta, C_phi)` on a regular `(theta, phi)` grid, with smooth
//! interpolation, CSV reading and writing.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

use glam::DVec3;
use num_complex::Complex64;

use crate::antenna::CVec3;
use crate::error::AntennaError;
use crate::pattern::{basis_at, project_on_basis, FieldPattern};

/// Tolerance (degrees) when matching the angles of a CSV row to the regular grid.
pub const GRID_ANGLE_TOL_DEG: f64 = 1e-4;
/// Largest table accepted, in grid nodes (a 0.1 deg x 0.1 deg full sphere is 6.5 M).
pub const MAX_TABLE_NODES: usize = 8_000_000;
/// Header line of the complex CSV format.
pub const CSV_COMPLEX_HEADER: &str = "theta_deg,phi_deg,re_theta,im_theta,re_phi,im_phi";
/// Header line of the gain-only CSV format.
pub const CSV_GAIN_HEADER: &str = "theta_deg,phi_deg,gain_db";

/// A far-field pattern tabulated on the regular grid `theta_i = i pi / (n_theta - 1)`
/// (`i = 0..n_theta`, both poles included) by `phi_j = 2 pi j / n_phi` (`j = 0..n_phi`, the
/// wrap implied), `n_phi` even.
///
/// Interpolation is bicubic (Catmull-Rom, third-order accurate, C1) on the Cartesian
/// components of the complex field vector `C_theta theta_hat + C_phi phi_hat`, then projected
/// back on `(theta_hat, phi_hat)` at the query direction. The Cartesian components are smooth
/// on the sphere, so nothing special happens across the phi wrap (indices wrap modulo
/// `n_phi`) or at the poles: the stencil continues over a pole through the row on the other
/// side (row `-i` at `phi` is row `i` at `phi + pi`, the same point of the sphere). A
/// physical pattern has one field vector at each pole, so its pole rows agree in Cartesian
/// form; a table that violates this (e.g. an isotropic `C_theta = 1`) is still interpolated,
/// but near the pole it blends the row's values.
#[derive(Clone, PartialEq)]
pub struct PatternTable {
    name: String,
    n_theta: usize,
    n_phi: usize,
    /// `(C_theta, C_phi)` at node `i * n_phi + j`.
    nodes: Vec<(Complex64, Complex64)>,
    /// Cartesian field vector at each node.
    cartesian: Vec<CVec3>,
}

/// A table lookup's 4 x 4 nodes and their weights, and its direction (local frame).
#[derive(Debug, Clone, Copy)]
pub struct Stencil {
    grid: (usize, usize),
    nodes: [usize; 16],
    weights: [f64; 16],
    d: DVec3,
}

impl std::fmt::Debug for PatternTable {
    /// Name and grid only: the node values would fill a screen.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PatternTable")
            .field("name", &self.name)
            .field("n_theta", &self.n_theta)
            .field("n_phi", &self.n_phi)
            .finish_non_exhaustive()
    }
}

fn grid_error(message: String) -> AntennaError {
    AntennaError::InvalidParameter {
        parameter: "grid",
        message,
    }
}

impl PatternTable {
    /// Builds a table from node values, `nodes[i * n_phi + j]` at `(theta_i, phi_j)`.
    pub fn from_nodes(
        name: &str,
        n_theta: usize,
        n_phi: usize,
        nodes: Vec<(Complex64, Complex64)>,
    ) -> Result<Self, AntennaError> {
        if n_theta < 3 || n_phi < 4 || !n_phi.is_multiple_of(2) {
            return Err(grid_error(format!(
                "need n_theta >= 3 and an even n_phi >= 4, got {n_theta} x {n_phi}"
            )));
        }
        if n_theta.saturating_mul(n_phi) > MAX_TABLE_NODES {
            return Err(grid_error(format!(
                "{n_theta} x {n_phi} exceeds {MAX_TABLE_NODES} nodes"
            )));
        }
        if nodes.len() != n_theta * n_phi {
            return Err(grid_error(format!(
                "{} node values for a {n_theta} x {n_phi} grid",
                nodes.len()
            )));
        }
        if let Some(k) = nodes.iter().position(|(a, b)| {
            !(a.re.is_finite() && a.im.is_finite() && b.re.is_finite() && b.im.is_finite())
        }) {
            return Err(grid_error(format!("node {k} is not finite")));
        }
        let d_theta = PI / (n_theta - 1) as f64;
        let d_phi = 2.0 * PI / n_phi as f64;
        let cartesian = nodes
            .iter()
            .enumerate()
            .map(|(k, &(ct, cp))| {
                let (th, ph) = basis_at((k / n_phi) as f64 * d_theta, (k % n_phi) as f64 * d_phi);
                [
                    ct * th.x + cp * ph.x,
                    ct * th.y + cp * ph.y,
                    ct * th.z + cp * ph.z,
                ]
            })
            .collect();
        Ok(Self {
            name: name.to_string(),
            n_theta,
            n_phi,
            nodes,
            cartesian,
        })
    }

    /// Samples any pattern on the `n_theta x n_phi` grid.
    pub fn sample(
        pattern: &dyn FieldPattern,
        n_theta: usize,
        n_phi: usize,
    ) -> Result<Self, AntennaError> {
        if n_theta < 3 || n_phi < 4 || n_theta.saturating_mul(n_phi) > MAX_TABLE_NODES {
            return Err(grid_error(format!(
                "cannot sample a {n_theta} x {n_phi} grid"
            )));
        }
        let d_theta = PI / (n_theta - 1) as f64;
        let d_phi = 2.0 * PI / n_phi as f64;
        let nodes = (0..n_theta * n_phi)
            .map(|k| pattern.field_local((k / n_phi) as f64 * d_theta, (k % n_phi) as f64 * d_phi))
            .collect();
        Self::from_nodes(pattern.name(), n_theta, n_phi, nodes)
    }

    pub fn with_name(mut self, name: &str) -> Self {
        self.name = name.to_string();
        self
    }

    pub fn n_theta(&self) -> usize {
        self.n_theta
    }

    pub fn n_phi(&self) -> usize {
        self.n_phi
    }

    /// Grid step in theta, radians.
    pub fn theta_step_rad(&self) -> f64 {
        PI / (self.n_theta - 1) as f64
    }

    /// Grid step in phi, radians.
    pub fn phi_step_rad(&self) -> f64 {
        2.0 * PI / self.n_phi as f64
    }

    /// `(C_theta, C_phi)` stored at node `(i, j)`.
    pub fn node(&self, i_theta: usize, j_phi: usize) -> (Complex64, Complex64) {
        self.nodes[i_theta * self.n_phi + j_phi]
    }

    /// Index of a Cartesian node, with the stencil continued over the poles and across the
    /// wrap.
    fn cart_index(&self, i: isize, j: isize) -> usize {
        let last = self.n_theta as isize - 1;
        let n_phi = self.n_phi as isize;
        let (i, j) = if i < 0 {
            (-i, j + n_phi / 2)
        } else if i > last {
            (2 * last - i, j + n_phi / 2)
        } else {
            (i, j)
        };
        i as usize * self.n_phi + j.rem_euclid(n_phi) as usize
    }

    /// The interpolated Cartesian field vector (local frame) at `(theta, phi)`.
    pub fn interpolate_cartesian(&self, theta_rad: f64, phi_rad: f64) -> CVec3 {
        self.interpolate_stencil(&self.stencil_at(theta_rad, phi_rad, DVec3::ZERO))
    }

    /// The nodes and weights of a lookup at `(theta, phi)` (`d`: the direction, kept for
    /// [`Self::field_at`]).
    fn stencil_at(&self, theta_rad: f64, phi_rad: f64, d: DVec3) -> Stencil {
        let u = (theta_rad.clamp(0.0, PI) / self.theta_step_rad()).min((self.n_theta - 1) as f64);
        let i0 = (u.floor() as isize).min(self.n_theta as isize - 2);
        let t = u - i0 as f64;
        let v = phi_rad.rem_euclid(2.0 * PI) / self.phi_step_rad();
        let j0 = v.floor() as isize;
        let s = v - j0 as f64;
        let wt = catmull_rom_weights(t);
        let wp = catmull_rom_weights(s);
        let mut st = Stencil {
            grid: (self.n_theta, self.n_phi),
            nodes: [0; 16],
            weights: [0.0; 16],
            d,
        };
        for (a, wa) in wt.iter().enumerate() {
            for (b, wb) in wp.iter().enumerate() {
                st.nodes[a * 4 + b] = self.cart_index(i0 - 1 + a as isize, j0 - 1 + b as isize);
                st.weights[a * 4 + b] = wa * wb;
            }
        }
        st
    }

    fn interpolate_stencil(&self, st: &Stencil) -> CVec3 {
        let mut out = [Complex64::new(0.0, 0.0); 3];
        for (&n, &w) in st.nodes.iter().zip(&st.weights) {
            let c = &self.cartesian[n];
            for k in 0..3 {
                out[k] += c[k] * w;
            }
        }
        out
    }

    /// The lookup towards unit `d_local` as nodes and weights: a fixed antenna whose table
    /// changes from state to state (a coupled pair's) looks every table up in the same
    /// direction, so the angles and weights are found once ([`Self::field_at`]).
    pub fn stencil(&self, d_local: DVec3) -> Stencil {
        let theta = d_local.z.clamp(-1.0, 1.0).acos();
        let phi = d_local.y.atan2(d_local.x);
        self.stencil_at(theta, phi, d_local)
    }

    /// [`FieldPattern::field_local_vector`] through a [`Self::stencil`] of a table on the
    /// same grid (the same bits; another grid takes a fresh stencil).
    pub fn field_at(&self, st: &Stencil) -> CVec3 {
        if st.grid != (self.n_theta, self.n_phi) {
            return self.field_at(&self.stencil(st.d));
        }
        let v = self.interpolate_stencil(st);
        let d = st.d;
        let radial = v[0] * d.x + v[1] * d.y + v[2] * d.z;
        [
            v[0] - radial * d.x,
            v[1] - radial * d.y,
            v[2] - radial * d.z,
        ]
    }

    /// The table as CSV text in the complex format ([`CSV_COMPLEX_HEADER`]), nodes in theta
    /// then phi order, values with 9 significant digits.
    pub fn to_csv_string(&self) -> String {
        let mut s = String::with_capacity(self.nodes.len() * 72 + 256);
        let _ = writeln!(s, "# anteumbler pattern table: {}", self.name);
        let _ = writeln!(
            s,
            "# grid: n_theta={} (0..180 deg, poles included), n_phi={} (0..360 deg, wrap implied)",
            self.n_theta, self.n_phi
        );
        let _ = writeln!(
            s,
            "# C_theta, C_phi normalised so |C_theta|^2 + |C_phi|^2 = gain (linear)"
        );
        let _ = writeln!(s, "{CSV_COMPLEX_HEADER}");
        let dt = 180.0 / (self.n_theta - 1) as f64;
        let dp = 360.0 / self.n_phi as f64;
        for i in 0..self.n_theta {
            for j in 0..self.n_phi {
                let (ct, cp) = self.node(i, j);
                let _ = writeln!(
                    s,
                    "{},{},{:.8e},{:.8e},{:.8e},{:.8e}",
                    fmt_angle(i as f64 * dt),
                    fmt_angle(j as f64 * dp),
                    ct.re,
                    ct.im,
                    cp.re,
                    cp.im
                );
            }
        }
        s
    }

    /// Writes [`Self::to_csv_string`] to `path` (through a temporary file and a rename, so a
    /// failed write never leaves a half file).
    pub fn write_csv(&self, path: &Path) -> Result<(), AntennaError> {
        common::write_atomic(path, self.to_csv_string().as_bytes()).map_err(|e| AntennaError::Io {
            file: e.path,
            source: e.source,
        })
    }

    /// Parses a CSV table; `file` names the source in errors. Lines starting with `#` and
    /// blank lines are skipped; the first other line is the header, either
    /// [`CSV_COMPLEX_HEADER`] or [`CSV_GAIN_HEADER`] (spaces allowed). A gain-only table is
    /// taken as vertically polarised with zero phase: `C_theta = 10^(gain_db/20)`, `C_phi = 0`.
    /// The rows must cover the regular grid described at [`PatternTable`] exactly once each
    /// (any order); a `phi = 360` column is accepted if it repeats `phi = 0`.
    pub fn from_csv_str(text: &str, file: &Path) -> Result<Self, AntennaError> {
        let parse_err = |line: usize, message: String| AntennaError::Parse {
            file: file.to_path_buf(),
            line,
            message,
        };
        let inconsistent = |message: String| AntennaError::Inconsistent {
            file: file.to_path_buf(),
            message,
        };
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(k, l)| (k + 1, l.trim()))
            .filter(|(_, l)| !l.is_empty() && !l.starts_with('#'));
        let (header_line, header) = lines
            .next()
            .ok_or_else(|| inconsistent("no header line and no data".into()))?;
        let header_fields: Vec<String> =
            header.split(',').map(|f| f.trim().to_lowercase()).collect();
        let complex_fields: Vec<&str> = CSV_COMPLEX_HEADER.split(',').collect();
        let gain_fields: Vec<&str> = CSV_GAIN_HEADER.split(',').collect();
        let complex = if header_fields == complex_fields {
            true
        } else if header_fields == gain_fields {
            false
        } else {
            return Err(parse_err(
                header_line,
                format!(
                    "header `{header}` is neither `{CSV_COMPLEX_HEADER}` nor `{CSV_GAIN_HEADER}`"
                ),
            ));
        };
        let names: &[&str] = if complex {
            &complex_fields
        } else {
            &gain_fields
        };
        let mut rows: Vec<(usize, f64, f64, Complex64, Complex64)> = Vec::new();
        for (line, l) in lines {
            let fields: Vec<&str> = l.split(',').map(str::trim).collect();
            if fields.len() != names.len() {
                return Err(parse_err(
                    line,
                    format!(
                        "{} fields, expected {} ({})",
                        fields.len(),
                        names.len(),
                        names.join(",")
                    ),
                ));
            }
            let mut v = [0.0; 6];
            for (k, f) in fields.iter().enumerate() {
                v[k] = f
                    .parse::<f64>()
                    .ok()
                    .filter(|x| x.is_finite())
                    .ok_or_else(|| {
                        parse_err(
                            line,
                            format!("field `{}`: `{f}` is not a finite number", names[k]),
                        )
                    })?;
            }
            let (ct, cp) = if complex {
                (Complex64::new(v[2], v[3]), Complex64::new(v[4], v[5]))
            } else {
                (
                    Complex64::new(10f64.powf(v[2] / 20.0), 0.0),
                    Complex64::new(0.0, 0.0),
                )
            };
            if !(0.0..=180.0 + GRID_ANGLE_TOL_DEG).contains(&(v[0] + GRID_ANGLE_TOL_DEG)) {
                return Err(parse_err(
                    line,
                    format!("field `theta_deg`: {} is outside [0, 180]", v[0]),
                ));
            }
            if !(0.0..=360.0 + GRID_ANGLE_TOL_DEG).contains(&(v[1] + GRID_ANGLE_TOL_DEG)) {
                return Err(parse_err(
                    line,
                    format!("field `phi_deg`: {} is outside [0, 360]", v[1]),
                ));
            }
            rows.push((line, v[0], v[1], ct, cp));
        }
        if rows.is_empty() {
            return Err(inconsistent("no data rows".into()));
        }
        let thetas = distinct(rows.iter().map(|r| r.1));
        let mut phis = distinct(rows.iter().map(|r| r.2));
        let has_360 = phis
            .last()
            .is_some_and(|p| (p - 360.0).abs() < GRID_ANGLE_TOL_DEG);
        if has_360 {
            phis.pop();
        }
        let n_theta = thetas.len();
        let n_phi = phis.len();
        check_regular(
            &thetas,
            0.0,
            180.0 / (n_theta.max(2) - 1) as f64,
            "theta_deg",
        )
        .map_err(inconsistent)?;
        if (thetas[n_theta - 1] - 180.0).abs() > GRID_ANGLE_TOL_DEG {
            return Err(inconsistent(format!(
                "theta_deg must run from 0 to 180; the largest is {}",
                thetas[n_theta - 1]
            )));
        }
        check_regular(&phis, 0.0, 360.0 / n_phi.max(1) as f64, "phi_deg").map_err(inconsistent)?;
        if n_theta < 3 || n_phi < 4 || !n_phi.is_multiple_of(2) {
            return Err(inconsistent(format!(
                "grid is {n_theta} theta x {n_phi} phi values; need >= 3 theta values and an even number >= 4 of phi values"
            )));
        }
        let dt = 180.0 / (n_theta - 1) as f64;
        let dp = 360.0 / n_phi as f64;
        let mut nodes: Vec<Option<(Complex64, Complex64)>> = vec![None; n_theta * n_phi];
        let mut wrap_rows = Vec::new();
        for &(line, t, p, ct, cp) in &rows {
            let i = (t / dt).round() as usize;
            let j = (p / dp).round() as usize;
            if j == n_phi {
                wrap_rows.push((line, i, ct, cp));
                continue;
            }
            let slot = &mut nodes[i * n_phi + j];
            if slot.is_some() {
                return Err(parse_err(
                    line,
                    format!("duplicate grid node theta={t} phi={p}"),
                ));
            }
            *slot = Some((ct, cp));
        }
        if let Some(k) = nodes.iter().position(Option::is_none) {
            return Err(inconsistent(format!(
                "grid node theta={} phi={} is missing ({} of {} nodes present)",
                fmt_angle((k / n_phi) as f64 * dt),
                fmt_angle((k % n_phi) as f64 * dp),
                nodes.iter().filter(|n| n.is_some()).count(),
                nodes.len()
            )));
        }
        let nodes: Vec<(Complex64, Complex64)> = nodes.into_iter().flatten().collect();
        for (line, i, ct, cp) in wrap_rows {
            let (a, b) = nodes[i * n_phi];
            let scale = 1e-6 * (1.0 + a.norm() + b.norm());
            if (a - ct).norm() > scale || (b - cp).norm() > scale {
                return Err(parse_err(
                    line,
                    "the phi=360 value differs from the phi=0 value".into(),
                ));
            }
        }
        let name = file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| "table".into());
        Self::from_nodes(&name, n_theta, n_phi, nodes).map_err(|e| inconsistent(e.to_string()))
    }
}

impl FieldPattern for PatternTable {
    fn field_local(&self, theta_rad: f64, phi_rad: f64) -> (Complex64, Complex64) {
        let v = self.interpolate_cartesian(theta_rad, phi_rad);
        project_on_basis(&v, theta_rad, phi_rad)
    }
    /// The interpolated vector less its radial part: `v - (v . d) d` is `C_theta theta_hat +
    /// C_phi phi_hat` of [`Self::field_local`] (the basis is orthonormal), without the angles'
    /// `sin`/`cos`.
    fn field_local_vector(&self, d_local: DVec3) -> Option<CVec3> {
        Some(self.field_at(&self.stencil(d_local)))
    }
    fn as_table(&self) -> Option<&PatternTable> {
        Some(self)
    }
    fn name(&self) -> &str {
        &self.name
    }
}

/// Catmull-Rom weights of the nodes at offsets -1, 0, 1, 2 for a fraction `t` in [0, 1].
fn catmull_rom_weights(t: f64) -> [f64; 4] {
    let t2 = t * t;
    let t3 = t2 * t;
    [
        0.5 * (-t3 + 2.0 * t2 - t),
        0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
        0.5 * (-3.0 * t3 + 4.0 * t2 + t),
        0.5 * (t3 - t2),
    ]
}

/// Angle in degrees printed with at most 6 decimals and no trailing zeros.
fn fmt_angle(deg: f64) -> String {
    let s = format!("{deg:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}

/// Sorted distinct values, merging values closer than [`GRID_ANGLE_TOL_DEG`].
fn distinct(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(f64::total_cmp);
    let mut out: Vec<f64> = Vec::new();
    for x in v {
        if out.last().is_none_or(|l| x - l > GRID_ANGLE_TOL_DEG) {
            out.push(x);
        }
    }
    out
}

fn check_regular(values: &[f64], start: f64, step: f64, field: &str) -> Result<(), String> {
    for (k, v) in values.iter().enumerate() {
        let expect = start + k as f64 * step;
        if (v - expect).abs() > GRID_ANGLE_TOL_DEG {
            return Err(format!(
                "{field} values are not a regular grid from {start} in steps of {step}: value {k} is {v}, expected {expect}"
            ));
        }
    }
    Ok(())
}
