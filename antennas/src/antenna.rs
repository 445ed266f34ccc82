//! An antenna: a field pattern, an orientation and a phase-centre offset.

use std::sync::Arc;

use glam::{DMat3, DVec3};
use num_complex::Complex64;

use crate::pattern::FieldPattern;

/// A complex vector in the world frame (a polarised field).
pub type CVec3 = [Complex64; 3];

/// The paper's axis `e(alpha, beta) = (sin a cos b, sin a sin b, cos a)`.
pub fn axis_from_tilt(alpha_rad: f64, beta_rad: f64) -> DVec3 {
    DVec3::new(
        alpha_rad.sin() * beta_rad.cos(),
        alpha_rad.sin() * beta_rad.sin(),
        alpha_rad.cos(),
    )
}

/// Rotation taking local +z to `e(alpha, beta)`: `Rz(beta) * Ry(alpha)`.
pub fn world_from_tilt(alpha_rad: f64, beta_rad: f64) -> DMat3 {
    DMat3::from_rotation_z(beta_rad) * DMat3::from_rotation_y(alpha_rad)
}

/// Full rotation `Rz(beta) * Ry(alpha) * Rz(roll)`: the antenna first turns by `roll_rad`
/// about its own axis, then tilts to `e(alpha, beta)`. Needed for patterns that are not
/// axially symmetric (a bent element, an MSI sector); with `roll = 0` it is
/// [`world_from_tilt`].
pub fn world_from_tilt_roll(alpha_rad: f64, beta_rad: f64, roll_rad: f64) -> DMat3 {
    world_from_tilt(alpha_rad, beta_rad) * DMat3::from_rotation_z(roll_rad)
}

/// An antenna placed in the world: its pattern, the rotation from its local frame to the
/// world frame, and the offset of its phase centre from its mounting point (local frame).
#[derive(Debug, Clone)]
pub struct Antenna {
    pub pattern: Arc<dyn FieldPattern>,
    /// Columns are the antenna's local x, y, z axes in world coordinates.
    pub world_from_antenna: DMat3,
    /// Phase centre relative to the mounting (pivot) point, in the antenna's local frame,
    /// metres. An AP antenna pivots at its base, so its element centre moves when it tilts.
    pub phase_centre_local_m: DVec3,
}

impl Antenna {
    /// An upright antenna (local frame = world frame), phase centre at the mounting point.
    pub fn new(pattern: Arc<dyn FieldPattern>) -> Self {
        Self {
            pattern,
            world_from_antenna: DMat3::IDENTITY,
            phase_centre_local_m: DVec3::ZERO,
        }
    }

    /// The same antenna with its axis tilted to `e(alpha, beta)`.
    pub fn with_tilt(mut self, alpha_rad: f64, beta_rad: f64) -> Self {
        self.world_from_antenna = world_from_tilt(alpha_rad, beta_rad);
        self
    }

    /// An AP antenna on a pivot at its base: tilted to `e(alpha, beta)`, element centre (the
    /// phase centre) at `element_centre_height_m` along the antenna's own axis above the pivot,
    /// so tilting the antenna moves its element centre by
    /// `h (e(alpha, beta) - z)` relative to the upright position.
    pub fn ap_mounted(
        pattern: Arc<dyn FieldPattern>,
        alpha_rad: f64,
        beta_rad: f64,
        element_centre_height_m: f64,
    ) -> Self {
        Self::new(pattern)
            .with_tilt(alpha_rad, beta_rad)
            .with_phase_centre(DVec3::new(0.0, 0.0, element_centre_height_m))
    }

    /// An antenna with an arbitrary rotation (columns: local x, y, z in world coordinates;
    /// must be a proper rotation), phase centre at the mounting point.
    pub fn rotated(pattern: Arc<dyn FieldPattern>, world_from_antenna: DMat3) -> Self {
        Self::new(pattern).with_rotation(world_from_antenna)
    }

    /// The same antenna turned by [`world_from_tilt_roll`].
    pub fn with_tilt_roll(mut self, alpha_rad: f64, beta_rad: f64, roll_rad: f64) -> Self {
        self.world_from_antenna = world_from_tilt_roll(alpha_rad, beta_rad, roll_rad);
        self
    }

    /// Replaces the rotation (columns: local axes in world coordinates).
    pub fn with_rotation(mut self, world_from_antenna: DMat3) -> Self {
        self.world_from_antenna = world_from_antenna;
        self
    }

    /// Replaces the phase-centre offset (local frame, metres).
    pub fn with_phase_centre(mut self, phase_centre_local_m: DVec3) -> Self {
        self.phase_centre_local_m = phase_centre_local_m;
        self
    }

    /// The antenna's axis (local +z) in the world frame.
    pub fn axis_world(&self) -> DVec3 {
        self.world_from_antenna.z_axis
    }

    /// Phase-centre offset from the mounting point in the world frame, metres.
    pub fn phase_centre_offset_world_m(&self) -> DVec3 {
        self.world_from_antenna * self.phase_centre_local_m
    }

    /// Phase centre in the world for an antenna mounted at `mount_world_m`.
    pub fn phase_centre_world_m(&self, mount_world_m: DVec3) -> DVec3 {
        mount_world_m + self.phase_centre_offset_world_m()
    }

    /// Gain (linear) towards world direction `dir_world`: `|C|^2`.
    pub fn gain_world(&self, dir_world: DVec3) -> f64 {
        self.field_world(dir_world)
            .iter()
            .map(|c| c.norm_sqr())
            .sum()
    }

    /// World direction `dir_world` (any length > 0) as a unit vector in the antenna's frame.
    pub fn local_dir(&self, dir_world: DVec3) -> DVec3 {
        (self.world_from_antenna.transpose() * dir_world).normalize()
    }

    /// A local-frame complex vector in the world frame.
    pub fn vector_to_world(&self, v: CVec3) -> CVec3 {
        let r = self.world_from_antenna;
        let (x, y, z) = (r.x_axis, r.y_axis, r.z_axis);
        [
            v[0] * x.x + v[1] * y.x + v[2] * z.x,
            v[0] * x.y + v[1] * y.y + v[2] * z.y,
            v[0] * x.z + v[1] * y.z + v[2] * z.z,
        ]
    }

    /// The far-field pattern as a world-frame complex vector `C_theta theta_hat + C_phi phi_hat`
    /// towards world direction `dir_world` (any length > 0); `|C|^2` is the gain.
    pub fn field_world(&self, dir_world: DVec3) -> CVec3 {
        let d_local = self.local_dir(dir_world);
        if let Some(v) = self.pattern.field_local_vector(d_local) {
            return self.vector_to_world(v);
        }
        let (c_theta, c_phi) = self.pattern.field_local_dir(d_local);
        let (theta_hat, phi_hat) = spherical_basis(d_local);
        let th = self.world_from_antenna * theta_hat;
        let ph = self.world_from_antenna * phi_hat;
        [
            c_theta * th.x + c_phi * ph.x,
            c_theta * th.y + c_phi * ph.y,
            c_theta * th.z + c_phi * ph.z,
        ]
    }
}

/// Unit vectors `(theta_hat, phi_hat)` at unit direction `d`. On the poles, where they are
/// undefined, the limit along phi = 0 is used (theta_hat = +-x, phi_hat = y).
pub fn spherical_basis(d: DVec3) -> (DVec3, DVec3) {
    let rho = (d.x * d.x + d.y * d.y).sqrt();
    let (cp, sp) = if rho < 1e-12 {
        (1.0, 0.0)
    } else {
        (d.x / rho, d.y / rho)
    };
    let ct = d.z;
    let st = rho;
    (DVec3::new(ct * cp, ct * sp, -st), DVec3::new(-sp, cp, 0.0))
}
