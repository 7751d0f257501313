//! World ↔ body velocity rotations and Eq. (23) in the world frame.
//!
//! Roll and pitch are locked (the 4-DOF model of Eq. 1–2), so the body frame
//! FRD differs from the world frame NED by the heading ψ only:
//! `v_world = R_z(ψ) v_body`, `v_body = R_z(ψ)ᵀ v_world`.
//!
//! Trigonometry goes through nalgebra's `ComplexField`: the standard library's
//! functions with `std`, libm's without (as in `seaband-autopilot`).

use nalgebra::{ComplexField, Vector3};

fn sin_cos(x: f64) -> (f64, f64) {
    <f64 as ComplexField>::sin_cos(x)
}

/// `R_z(ψ)ᵀ v`: a world-frame (NED) velocity in the body frame (FRD) of a vehicle
/// with heading `psi` (rad).
///
/// ```
/// use nalgebra::Vector3;
/// // Heading east: world east is body forward, world north is body left (−y).
/// let b = seaband_gnc::world_to_body(std::f64::consts::FRAC_PI_2, &Vector3::new(1.0, 1.0, 0.3));
/// assert!((b - Vector3::new(1.0, -1.0, 0.3)).norm() < 1e-12);
/// ```
pub fn world_to_body(psi: f64, v_world: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = sin_cos(psi);
    Vector3::new(
        c * v_world.x + s * v_world.y,
        -s * v_world.x + c * v_world.y,
        v_world.z,
    )
}

/// `R_z(ψ) v`: a body-frame (FRD) velocity in the world frame (NED).
pub fn body_to_world(psi: f64, v_body: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = sin_cos(psi);
    Vector3::new(
        c * v_body.x - s * v_body.y,
        s * v_body.x + c * v_body.y,
        v_body.z,
    )
}

/// Eq. (23) before the rotation into the body: the desired world-frame velocity
/// `R_z(χ_d) R_y(Γ_d) [U_d, 0, 0]ᵀ = U_d [cos Γ_d cos χ_d, cos Γ_d sin χ_d, −sin Γ_d]ᵀ`
/// for course χ_d (Eq. 24), elevation Γ_d (Eq. 25, positive up) and speed U_d
/// (Eq. 26 or 32).
///
/// ```
/// // Course east, elevation 30° up, U = 0.2 m/s.
/// let v = seaband_gnc::course_velocity_world(std::f64::consts::FRAC_PI_2, 30f64.to_radians(), 0.2);
/// assert!(v.x.abs() < 1e-12 && (v.y - 0.2 * 30f64.to_radians().cos()).abs() < 1e-12);
/// assert!((v.z + 0.1).abs() < 1e-12);
/// ```
pub fn course_velocity_world(course: f64, elevation: f64, speed: f64) -> Vector3<f64> {
    let (sc, cc) = sin_cos(course);
    let (sg, cg) = sin_cos(elevation);
    Vector3::new(speed * cg * cc, speed * cg * sc, -speed * sg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotations_are_inverse() {
        let v = Vector3::new(0.3, -0.7, 0.2);
        for k in -7..=7 {
            let psi = 0.45 * f64::from(k);
            let back = body_to_world(psi, &world_to_body(psi, &v));
            assert!((back - v).norm() < 1e-12, "ψ = {psi}: {back:?}");
        }
    }

    #[test]
    fn eq_23_body_velocity_is_the_rotated_world_velocity() {
        // Course 40°, elevation −10° (down), heading 100°: the body velocity of Eq. (23),
        // U [cos Γ cos(χ − ψ), cos Γ sin(χ − ψ), −sin Γ], is R_z(ψ)ᵀ of the world one.
        let (chi, gamma, psi, u) = (
            40f64.to_radians(),
            -10f64.to_radians(),
            100f64.to_radians(),
            0.3,
        );
        let body = world_to_body(psi, &course_velocity_world(chi, gamma, u));
        let expected = Vector3::new(
            u * gamma.cos() * (chi - psi).cos(),
            u * gamma.cos() * (chi - psi).sin(),
            -u * gamma.sin(),
        );
        assert!((body - expected).norm() < 1e-12, "{body:?} vs {expected:?}");
    }
}
