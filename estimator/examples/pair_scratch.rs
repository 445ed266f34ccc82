use antennas::FieldPattern;
use glam::DVec3;
fn main() {
    let sc = rooms::scenario::Scenario::builtin("hall").unwrap();
    let mut ap = sc.ap_by_id("AP2").unwrap().clone();
    for (ty, f) in [
        ("half_wave", 5.19e9),
        ("dipole_2dbi", 5.19e9),
        ("sleeve_3dbi", 5.19e9),
    ] {
        for layout in [
            rooms::scenario::Layout::Linear,
            rooms::scenario::Layout::Triangular,
        ] {
            ap.layout = layout;
            ap.antenna_type = if ty == "half_wave" {
                "dipole_2dbi".into()
            } else {
                ty.into()
            };
            let ants = estimator::platform::scenario_ap_antennas(&ap, f, None).unwrap();
            let lambda = 299792458.0 / f;
            let e = if ty == "half_wave" {
                antennas::coupling::WireElement::dipole(0.5 * lambda, 0.002 * lambda, f).unwrap()
            } else {
                antennas::ApAntennaType::from_name(ty)
                    .unwrap()
                    .wire_element(f)
                    .unwrap()
            };
            let origin = ants[0].position_m;
            let placed: Vec<_> = ants
                .iter()
                .map(|a| antennas::coupling::Placed {
                    element: &e,
                    world_from_antenna: a.antenna.world_from_antenna,
                    centre_m: a.position_m - origin,
                })
                .collect();
            let pats = antennas::coupling::embedded_patterns(&placed, f, 50.0, "x").unwrap();
            let mut line = format!("{ty} {layout:?}:");
            for (i, p) in pats.iter().enumerate() {
                let r = ants[i].antenna.world_from_antenna;
                let axis = r.z_axis;
                let mut worst: f64 = 0.0;
                for k in 0..72 {
                    let ph = k as f64 * 5f64.to_radians();
                    let d = DVec3::new(ph.cos(), ph.sin(), 0.0);
                    let dl = r.transpose() * d;
                    let (ct, cp) = p.field_local_dir(dl);
                    let (th, phh) = antennas::spherical_basis(dl);
                    let v: Vec<_> = (0..3)
                        .map(|j| ct * (r * th)[j] + cp * (r * phh)[j])
                        .collect();
                    // plane basis: z and t = d x z ... use zhat and horizontal perp
                    let t = DVec3::new(-ph.sin(), ph.cos(), 0.0);
                    let vz = v[2];
                    let vt = v[0] * t.x + v[1] * t.y;
                    let pol =
                        0.5 * (2.0 * (vz.conj() * vt).re).atan2(vz.norm_sqr() - vt.norm_sqr());
                    let proj = (axis.dot(t)).atan2(axis.z);
                    let mut dd = (pol - proj).to_degrees();
                    dd = (dd + 90.0).rem_euclid(180.0) - 90.0;
                    if (axis - d * axis.dot(d)).length() > 0.3 {
                        worst = worst.max(dd.abs());
                    }
                }
                line += &format!(" ant{}: {:.1}", i + 1, worst);
            }
            println!("{line}");
        }
    }
}
