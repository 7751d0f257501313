//! Thrusters: geometry in the body frame and their limits (App. A).

use alloc::string::String;
use nalgebra::{Vector3, Vector4};

/// One thruster, in the body FRD frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Thruster {
    /// Name (the URDF joint name).
    pub name: String,
    /// Position of the thruster in the body frame (m, FRD).
    pub position_body: Vector3<f64>,
    /// Unit direction of positive thrust in the body frame (FRD).
    pub direction_body: Vector3<f64>,
    /// Most negative (reverse) force (N), e.g. −85 for the Argus (App. A).
    pub f_min: f64,
    /// Largest forward force (N), e.g. 117.5 for the Argus (App. A).
    pub f_max: f64,
    /// Largest rate of change of force (N/s); `None` = unlimited.
    pub rate_limit_n_per_s: Option<f64>,
}

impl Thruster {
    /// Generalised force `[X, Y, Z, N]` produced by 1 N of this thruster:
    /// `X, Y, Z` = direction, `N = (r × d)_z = r_x d_y − r_y d_x`.
    pub fn generalized_force_per_newton(&self) -> Vector4<f64> {
        let d = self.direction_body;
        let r = self.position_body;
        Vector4::new(d.x, d.y, d.z, r.x * d.y - r.y * d.x)
    }
}
