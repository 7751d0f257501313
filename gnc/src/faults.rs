//! Failed thrusters, as the pilot knows them (issue 16 §2): the allocation over the thrusters
//! that still work, the τ envelope they leave, and the guidance's `U_max` lowered to it.
//!
//! [`ThrusterFaults`] wraps the autopilot's [`ThrustAllocator`] (box-constrained least squares
//! over the working thrusters, a stuck thruster a known force the others cancel) for the
//! pilot's nominal model. A vehicle tells its [`crate::Pilot`] of a failure
//! ([`crate::Pilot::set_thruster_health`], [`crate::Pilot::mark_thrusters_failed`]); from then
//! on:
//!
//! * **Allocation.** [`crate::Pilot::allocate`] spreads the controller's τ over the healthy
//!   thrusters and gives the τ they really produce (for a vehicle that commands thrusters,
//!   or one that must not ask its autopilot for more than it can give).
//! * **Envelope.** [`crate::Pilot::envelope`]: the largest force or moment per axis
//!   ([`TauEnvelope`]); [`crate::Pilot::speed_envelope`]: the steady speeds it allows under
//!   the model's damping (Eq. 1 in steady straight motion, [`SpeedEnvelope`]).
//! * **Speed.** The guidance's `U_max` (the top of Eq. 26's ramp and of Eq. 32's clamp) is
//!   capped by the rule of [`derated_u_max`], so the band is never flown faster than the
//!   broken vehicle can hold with a margin.
//!
//! While every thruster is healthy none of this changes anything: `U_max` is the
//! configuration's, bit for bit.

use seaband_autopilot::{
    AllocatorParams, AutopilotError, SpeedEnvelope, TauEnvelope, ThrustAllocator, ThrusterHealth,
};
use seaband_planner::GuidanceParams;
use seaband_vehicles::VehicleModel;

/// The fraction `κ` of the broken vehicle's top steady speed that the guidance may ask for
/// (−): [`derated_u_max`] caps `U_max` at `κ · s_min`. The remaining `1 − κ` of the speed
/// (about `1 − κ²` ≈ 36 % of the thrust, with quadratic damping) is the controller's margin
/// for the current, the waves and the turns of the band.
pub const ENVELOPE_SPEED_FRACTION: f64 = 0.8;

/// The slowest of the steady speeds the guidance's setpoints need (m/s): forward surge, and
/// heave both ways. The guidance flies the band's direction with ψ_d = χ_d (Sec. 4.1), so its
/// body velocity (Eq. 23) is `U_d [cos Γ_d, ·, −sin Γ_d]` in steady tracking: surge forward
/// and heave of either sign, rarely sway or reverse. Taking the slowest of the three keeps the
/// rule independent of the band's elevation Γ_d (Eq. 25), at the price of being conservative
/// on a level leg after a vertical thruster failure.
/// A NaN speed counts as 0 m/s (no speed known, none assumed).
pub fn guidance_speed_limit(speeds: &SpeedEnvelope) -> f64 {
    [
        speeds.surge_forward_m_s,
        speeds.heave_down_m_s,
        speeds.heave_up_m_s,
    ]
    .into_iter()
    .map(|s| if s.is_nan() { 0.0 } else { s })
    .fold(f64::INFINITY, f64::min)
}

/// The guidance's `U_max` after a thruster fault (m/s).
///
/// **Rule.** `U_max' = max(U_min, min(U_max, κ · s_min))`, with `κ` =
/// [`ENVELOPE_SPEED_FRACTION`] and `s_min` = [`guidance_speed_limit`] of the speed envelope of
/// the working thrusters. `U_max` only goes down: a vehicle whose configured `U_max` is well
/// inside what its remaining thrusters can hold flies as before (e.g. the Argus Mini's field
/// `U_max` = 0.25 m/s with one horizontal thruster dead). It never goes below `U_min`, which
/// the guidance laws need (`0 < U_min ≤ U_max`, Eq. 26 and 32); when even `U_min` exceeds
/// `κ · s_min` the result is `U_min` and [`DeratedSpeed::below_u_min`] says so.
pub fn derated_u_max(guidance: &GuidanceParams, speeds: &SpeedEnvelope) -> DeratedSpeed {
    let limit = ENVELOPE_SPEED_FRACTION * guidance_speed_limit(speeds);
    DeratedSpeed {
        u_max: guidance.u_max.min(limit).max(guidance.u_min),
        limit_m_s: limit,
        below_u_min: limit < guidance.u_min,
    }
}

/// What [`derated_u_max`] decided.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DeratedSpeed {
    /// The `U_max` the guidance flies (m/s).
    pub u_max: f64,
    /// `κ · s_min` (m/s): the cap the envelope sets.
    pub limit_m_s: f64,
    /// The cap is below `U_min`: the vehicle cannot hold even the slowest speed the guidance
    /// asks for with the margin (it flies `U_min` anyway).
    pub below_u_min: bool,
}

/// The pilot's view of its thrusters (module docs).
#[derive(Debug, Clone)]
pub struct ThrusterFaults {
    allocator: ThrustAllocator,
    model: VehicleModel,
    speeds: SpeedEnvelope,
}

impl ThrusterFaults {
    /// All thrusters of `model` healthy.
    ///
    /// # Errors
    /// A vehicle the allocator cannot handle (no thrusters, more than
    /// [`seaband_autopilot::MAX_THRUSTERS`], bad limits, a DOF it cannot produce).
    pub fn new(model: &VehicleModel) -> Result<Self, AutopilotError> {
        let allocator = ThrustAllocator::new(model, AllocatorParams::default())?;
        let speeds = SpeedEnvelope::new(model, allocator.envelope());
        Ok(Self {
            allocator,
            model: model.clone(),
            speeds,
        })
    }

    /// Sets the health of thruster `thruster` (vehicle file order).
    ///
    /// # Errors
    /// An index out of range or invalid numbers; nothing changes then.
    pub fn set_health(
        &mut self,
        thruster: usize,
        health: ThrusterHealth,
    ) -> Result<(), AutopilotError> {
        self.allocator.set_health(thruster, health)?;
        self.speeds = SpeedEnvelope::new(&self.model, self.allocator.envelope());
        Ok(())
    }

    /// Every thruster healthy again.
    pub fn reset(&mut self) {
        self.allocator.reset_health();
        self.speeds = SpeedEnvelope::new(&self.model, self.allocator.envelope());
    }

    /// Some thruster is not healthy.
    pub fn any_fault(&self) -> bool {
        self.allocator
            .health()
            .iter()
            .any(|h| *h != ThrusterHealth::Healthy)
    }

    /// The allocator, with the health it knows of.
    pub fn allocator(&self) -> &ThrustAllocator {
        &self.allocator
    }

    /// The steady speeds the working thrusters allow.
    pub fn speeds(&self) -> &SpeedEnvelope {
        &self.speeds
    }

    /// The guidance parameters to fly: `nominal` with `U_max` from [`derated_u_max`] when a
    /// thruster has failed, `nominal` itself otherwise.
    pub fn guidance(&self, nominal: &GuidanceParams) -> GuidanceParams {
        if !self.any_fault() {
            return nominal.clone();
        }
        GuidanceParams {
            u_max: derated_u_max(nominal, &self.speeds).u_max,
            ..nominal.clone()
        }
    }

    /// The envelope.
    pub fn envelope(&self) -> &TauEnvelope {
        self.allocator.envelope()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn speeds(surge: f64, down: f64, up: f64) -> SpeedEnvelope {
        SpeedEnvelope {
            surge_forward_m_s: surge,
            surge_reverse_m_s: 9.0,
            sway_starboard_m_s: 9.0,
            sway_port_m_s: 9.0,
            heave_down_m_s: down,
            heave_up_m_s: up,
            yaw_rate_starboard_rad_s: 9.0,
            yaw_rate_port_rad_s: 9.0,
        }
    }

    #[test]
    fn the_rule_caps_u_max_at_a_fraction_of_the_slowest_needed_speed() {
        let g = GuidanceParams::simulation(); // U 0.1-0.5 m/s
        // Plenty of speed left: U_max stays.
        let d = derated_u_max(&g, &speeds(1.0, 0.9, 0.8));
        assert_eq!(d.u_max, 0.5);
        assert!(!d.below_u_min);
        // Surge is the slowest: 0.8 · 0.4 = 0.32 m/s.
        let d = derated_u_max(&g, &speeds(0.4, 0.9, 0.8));
        assert!((d.u_max - 0.32).abs() < 1e-12, "{d:?}");
        // Heave up is the slowest: 0.8 · 0.3 = 0.24 m/s.
        let d = derated_u_max(&g, &speeds(0.9, 0.9, 0.3));
        assert!((d.u_max - 0.24).abs() < 1e-12, "{d:?}");
        // Below U_min: U_min, flagged.
        let d = derated_u_max(&g, &speeds(0.05, 0.9, 0.9));
        assert_eq!(d.u_max, g.u_min);
        assert!(d.below_u_min);
        // No speed at all (a stuck thruster nothing can cancel), or NaN: U_min.
        assert_eq!(derated_u_max(&g, &speeds(0.0, 0.9, 0.9)).u_max, g.u_min);
        assert_eq!(
            derated_u_max(&g, &speeds(f64::NAN, 0.9, 0.9)).u_max,
            g.u_min
        );
    }

    /// Every single-thruster loss of the Argus Mini: the flown `U_max` is the rule applied to
    /// the speeds of the allocator's envelope, never above the nominal, and never more than
    /// `κ` of any speed the guidance needs.
    #[test]
    fn every_single_loss_of_the_argus_derates_by_the_rule() {
        let model = seaband_vehicles::builtin::argus_mini();
        let nominal = GuidanceParams::simulation();
        let mut f = ThrusterFaults::new(&model).unwrap();
        assert!(!f.any_fault());
        assert_eq!(f.guidance(&nominal), nominal);
        let healthy = *f.speeds();
        for j in 0..model.thrusters.len() {
            f.reset();
            f.set_health(j, ThrusterHealth::Dead).unwrap();
            let s = *f.speeds();
            // The envelope only shrinks.
            assert!(s.surge_forward_m_s <= healthy.surge_forward_m_s + 1e-9);
            assert!(s.heave_up_m_s <= healthy.heave_up_m_s + 1e-9);
            let flown = f.guidance(&nominal).u_max;
            let expected = nominal
                .u_max
                .min(ENVELOPE_SPEED_FRACTION * s.surge_forward_m_s)
                .min(ENVELOPE_SPEED_FRACTION * s.heave_down_m_s)
                .min(ENVELOPE_SPEED_FRACTION * s.heave_up_m_s)
                .max(nominal.u_min);
            assert_eq!(flown, expected, "thruster {j}");
            assert!(
                flown < nominal.u_max,
                "thruster {j}: every loss costs speed at 0.5 m/s"
            );
        }
        // A horizontal thruster (0): surge 0.75 → 0.24 m/s, U_max 0.5 → ~0.20 m/s.
        f.reset();
        f.set_health(0, ThrusterHealth::Dead).unwrap();
        let u = f.guidance(&nominal).u_max;
        assert!(u > 0.15 && u < 0.25, "{u}");
    }
}
