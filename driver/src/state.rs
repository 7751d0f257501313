//! The vehicle state as the driver knows it: the latest position and heading,
//! with the driver-clock time each was refreshed.
//!
//! Sources (Sec. 5.2.1 used motion capture directly, Sec. 6.1 USBL through the
//! EKF): MAVLink `LOCAL_POSITION_NED` (position, NED velocity), `ATTITUDE`
//! (heading ψ = yaw, yaw rate), `ODOMETRY` (position, quaternion, velocity),
//! or the external positioning feed ([`crate::feeds::PositionFix`]). Every
//! value is checked finite before it is stored.

use nalgebra::{UnitQuaternion, Vector3, Vector4};

/// `MAV_FRAME_LOCAL_NED`.
const FRAME_LOCAL_NED: u8 = 1;
/// `MAV_FRAME_BODY_FRD`.
const FRAME_BODY_FRD: u8 = 12;
/// `MAV_FRAME_LOCAL_FRD`.
const FRAME_LOCAL_FRD: u8 = 20;

/// The latest vehicle state.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct VehicleState {
    /// Position (m, world NED).
    pub position: Vector3<f64>,
    /// When `position` was refreshed (s, driver clock).
    pub position_s: Option<f64>,
    /// Heading ψ (rad).
    pub heading: f64,
    /// When `heading` was refreshed (s, driver clock).
    pub heading_s: Option<f64>,
    /// Velocity (m/s, world NED), if the source gives one.
    pub velocity_world: Option<Vector3<f64>>,
    /// Yaw rate r (rad/s), if known.
    pub yaw_rate: Option<f64>,
    /// The vehicle's `time_boot_ms` of the last position message (echoed in setpoints).
    pub vehicle_time_ms: u32,
}

impl VehicleState {
    /// When the fix (both position and heading) was last complete: the older of the two.
    pub fn fix_s(&self) -> Option<f64> {
        Some(self.position_s?.min(self.heading_s?))
    }

    /// The navigation state the pilot steers from: `η = [position, ψ]`, `ν` = the world
    /// velocity in the body frame (`R_z(ψ)ᵀ v`, zero if the source gives none) and the yaw
    /// rate (zero if unknown).
    pub fn nav_state(&self) -> seaband_gnc::NavState {
        let v = self.velocity_world.unwrap_or_else(Vector3::zeros);
        let v_body = seaband_gnc::world_to_body(self.heading, &v);
        seaband_gnc::NavState {
            eta: Vector4::new(
                self.position.x,
                self.position.y,
                self.position.z,
                self.heading,
            ),
            nu: Vector4::new(v_body.x, v_body.y, v_body.z, self.yaw_rate.unwrap_or(0.0)),
        }
    }

    /// `LOCAL_POSITION_NED`. Returns `false` (ignored) if a value is not finite.
    pub fn on_local_position(
        &mut self,
        now_s: f64,
        time_ms: u32,
        p: [f32; 3],
        v: [f32; 3],
    ) -> bool {
        if p.iter().chain(v.iter()).any(|x| !x.is_finite()) {
            return false;
        }
        self.position = Vector3::new(p[0].into(), p[1].into(), p[2].into());
        self.velocity_world = Some(Vector3::new(v[0].into(), v[1].into(), v[2].into()));
        self.position_s = Some(now_s);
        self.vehicle_time_ms = time_ms;
        true
    }

    /// `ATTITUDE` (yaw, yaw speed). Returns `false` if not finite.
    pub fn on_attitude(&mut self, now_s: f64, yaw: f32, yaw_rate: f32) -> bool {
        if !yaw.is_finite() || !yaw_rate.is_finite() {
            return false;
        }
        self.heading = yaw.into();
        self.yaw_rate = Some(yaw_rate.into());
        self.heading_s = Some(now_s);
        true
    }

    /// `ODOMETRY`: pose in `MAV_FRAME_LOCAL_NED`/`LOCAL_FRD`, velocity in the
    /// child frame (`BODY_FRD` is rotated to NED; `LOCAL_NED` taken as is).
    /// Returns `false` if the frame is unsupported or a value is not finite.
    #[allow(clippy::too_many_arguments)]
    pub fn on_odometry(
        &mut self,
        now_s: f64,
        time_ms: u32,
        frame: u8,
        child_frame: u8,
        p: [f32; 3],
        q: [f32; 4],
        v: [f32; 3],
        yaw_rate: f32,
    ) -> bool {
        if frame != FRAME_LOCAL_NED && frame != FRAME_LOCAL_FRD {
            return false;
        }
        if p.iter()
            .chain(q.iter())
            .chain(v.iter())
            .chain(std::iter::once(&yaw_rate))
            .any(|x| !x.is_finite())
        {
            return false;
        }
        let quat = nalgebra::Quaternion::new(q[0].into(), q[1].into(), q[2].into(), q[3].into());
        if quat.norm() < 1e-6 {
            return false;
        }
        let rot = UnitQuaternion::from_quaternion(quat);
        let (_, _, yaw) = rot.euler_angles();
        let v = Vector3::new(v[0].into(), v[1].into(), v[2].into());
        let v_world = match child_frame {
            FRAME_BODY_FRD => Some(rot * v),
            FRAME_LOCAL_NED => Some(v),
            _ => None,
        };
        self.position = Vector3::new(p[0].into(), p[1].into(), p[2].into());
        self.position_s = Some(now_s);
        self.velocity_world = v_world;
        self.heading = yaw;
        self.heading_s = Some(now_s);
        self.yaw_rate = Some(yaw_rate.into());
        self.vehicle_time_ms = time_ms;
        true
    }

    /// A fix from the positioning feed. The velocity is the finite difference of
    /// consecutive fixes (as the lab trials did, Sec. 5.2.1).
    pub fn on_fix(&mut self, now_s: f64, position: Vector3<f64>, heading: Option<f64>) {
        if let Some(last) = self.position_s
            && now_s > last
        {
            self.velocity_world = Some((position - self.position) / (now_s - last));
        }
        self.position = position;
        self.position_s = Some(now_s);
        if let Some(h) = heading {
            self.heading = h;
            self.heading_s = Some(now_s);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fix_needs_both_position_and_heading() {
        let mut s = VehicleState::default();
        assert_eq!(s.fix_s(), None);
        assert!(s.on_local_position(1.0, 1000, [1.0, 2.0, 3.0], [0.1, 0.0, 0.0]));
        assert_eq!(s.fix_s(), None);
        assert!(s.on_attitude(2.0, 0.5, 0.0));
        assert_eq!(s.fix_s(), Some(1.0));
        assert!(!s.on_local_position(3.0, 0, [f32::NAN, 0.0, 0.0], [0.0; 3]));
        assert_eq!(s.position, Vector3::new(1.0, 2.0, 3.0));
        assert!(!s.on_attitude(3.0, f32::INFINITY, 0.0));
        assert_eq!(s.heading, 0.5);
    }

    #[test]
    fn odometry_body_velocity_is_rotated() {
        let mut s = VehicleState::default();
        // Heading 90° (east): body forward 1 m/s is world east.
        let h = std::f32::consts::FRAC_PI_4;
        let q = [h.cos(), 0.0, 0.0, h.sin()];
        assert!(s.on_odometry(1.0, 5, 1, 12, [1.0, 2.0, 3.0], q, [1.0, 0.0, 0.0], 0.1));
        let v = s.velocity_world.unwrap();
        assert!((v - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-6, "{v}");
        assert!((s.heading - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
        assert!(!s.on_odometry(1.0, 5, 0, 12, [1.0, 2.0, 3.0], q, [1.0, 0.0, 0.0], 0.1));
    }

    #[test]
    fn positioning_fixes_are_differentiated() {
        let mut s = VehicleState::default();
        s.on_fix(0.0, Vector3::new(0.0, 0.0, 1.0), None);
        assert_eq!(s.velocity_world, None);
        s.on_fix(2.0, Vector3::new(1.0, 0.0, 1.0), Some(0.3));
        assert_eq!(s.velocity_world, Some(Vector3::new(0.5, 0.0, 0.0)));
        assert_eq!(s.fix_s(), Some(2.0));
    }
}
