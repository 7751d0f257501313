//! The simulated thrusters: allocation, saturation and rate limit (App. A),
//! thruster faults, and what was actually produced.
//!
//! Wraps [`seaband_vehicles::Allocator`] (`f = Bᵀ(BBᵀ)⁻¹τ`) and
//! [`seaband_vehicles::ThrusterLimiter`] (saturation to `[f_min, f_max]`, then
//! the rate limit) and reports the achieved generalised force `τ = B y` with the
//! per-thruster flags, so the controller and the recording can show saturation.
//!
//! **Faults (issue 16).** [`ThrusterSystem::fail`] breaks a thruster of the
//! *plant*: from then on it produces what its [`ThrusterHealth`] allows
//! ([`ThrusterHealth::produced_force`] of the limited command: nothing when dead,
//! its stuck force, or a fraction of its limits), whatever it is commanded. The
//! vehicle's allocation learns of the failure at once, as a real vehicle does from
//! its ESCs' telemetry, and — with fault-tolerant allocation on (the default,
//! [`ThrusterSystem::set_fault_tolerant`]) — re-allocates `τ` over the working
//! thrusters with [`seaband_autopilot::ThrustAllocator`] (box-constrained least
//! squares, a stuck thruster's force a known disturbance the others cancel). While
//! every thruster is healthy the allocation stays App. A's pseudo-inverse, so a
//! world without faults runs exactly as before faults existed. With fault-tolerant
//! allocation off, the pseudo-inverse keeps commanding the failed thruster as if it
//! worked.

use nalgebra::{DVector, Vector4};
use seaband_autopilot::{AllocatorParams, TauEnvelope, ThrustAllocator, ThrusterHealth};
use seaband_vehicles::{Allocator, LimitedThrust, ThrusterLimiter, VehicleError, VehicleModel};

/// What the thrusters did in one step.
#[derive(Debug, Clone, PartialEq)]
pub struct ThrustReport {
    /// Generalised force asked for, `τ_cmd` (N, N·m).
    pub commanded_tau: Vector4<f64>,
    /// Allocated thruster forces (N), before limits: `f = Bᵀ(BBᵀ)⁻¹τ_cmd`, or the
    /// fault-tolerant allocation once a thruster has failed.
    pub commanded_forces: DVector<f64>,
    /// Forces produced after saturation and rate limit (N), and after each thruster's
    /// fault ([`ThrusterSystem::fail`]).
    pub forces: DVector<f64>,
    /// Generalised force produced, `τ = B y` (N, N·m): what acts on the vehicle.
    pub achieved_tau: Vector4<f64>,
    /// Per thruster: the command was outside `[f_min, f_max]`.
    pub saturated: Vec<bool>,
    /// Per thruster: the rate limit changed the output.
    pub rate_limited: Vec<bool>,
}

impl ThrustReport {
    /// `true` if any thruster saturated or was rate limited.
    pub fn any_limited(&self) -> bool {
        self.saturated.iter().chain(&self.rate_limited).any(|&b| b)
    }
}

/// The thrusters of one simulated vehicle.
#[derive(Debug, Clone)]
pub struct ThrusterSystem {
    allocator: Allocator,
    limiter: ThrusterLimiter,
    /// The vehicle's fault-tolerant allocator, with the health it knows of; `None`
    /// for a vehicle it cannot handle (e.g. more than 12 thrusters).
    fault_tolerant: Option<ThrustAllocator>,
    use_fault_tolerant: bool,
    /// The health of the real (plant) thrusters.
    plant: Vec<ThrusterHealth>,
    f_min: Vec<f64>,
    f_max: Vec<f64>,
    last: ThrustReport,
}

impl ThrusterSystem {
    /// Thrusters of `model`, at rest.
    ///
    /// # Errors
    /// [`VehicleError::Allocation`] if the thrusters cannot produce every DOF.
    pub fn new(model: &VehicleModel) -> Result<Self, VehicleError> {
        let allocator = Allocator::new(model)?;
        let limiter = ThrusterLimiter::new(model);
        let n = allocator.thruster_count();
        Ok(Self {
            allocator,
            limiter,
            fault_tolerant: ThrustAllocator::new(model, AllocatorParams::default()).ok(),
            use_fault_tolerant: true,
            plant: vec![ThrusterHealth::Healthy; n],
            f_min: model.thrusters.iter().map(|t| t.f_min).collect(),
            f_max: model.thrusters.iter().map(|t| t.f_max).collect(),
            last: ThrustReport {
                commanded_tau: Vector4::zeros(),
                commanded_forces: DVector::zeros(n),
                forces: DVector::zeros(n),
                achieved_tau: Vector4::zeros(),
                saturated: vec![false; n],
                rate_limited: vec![false; n],
            },
        })
    }

    /// Overrides every thruster's rate limit (N/s; `None` = unlimited), e.g. the
    /// literal App. A reading `Some(1.5)`.
    pub fn set_rate_limit(&mut self, rate_limit_n_per_s: Option<f64>) {
        self.limiter.set_rate_limit(rate_limit_n_per_s);
    }

    /// Turns fault-tolerant allocation on (default) or off (App. A's pseudo-inverse over
    /// all thrusters whatever their health).
    pub fn set_fault_tolerant(&mut self, enabled: bool) {
        self.use_fault_tolerant = enabled;
    }

    /// Whether fault-tolerant allocation is on.
    pub fn fault_tolerant(&self) -> bool {
        self.use_fault_tolerant
    }

    /// Breaks thruster `thruster` (index in the vehicle file's order) of the plant from
    /// now on, and tells the vehicle's allocator (module docs).
    ///
    /// # Errors
    /// An index out of range or invalid numbers (a non-finite stuck force, a fraction
    /// outside `[0, 1]`); nothing changes then.
    pub fn fail(&mut self, thruster: usize, health: ThrusterHealth) -> Result<(), String> {
        health.validate().map_err(|e| e.to_string())?;
        let n = self.plant.len();
        let Some(slot) = self.plant.get_mut(thruster) else {
            return Err(format!(
                "thruster index {thruster} is out of range: the vehicle has {n} thrusters"
            ));
        };
        *slot = health;
        if let Some(ft) = self.fault_tolerant.as_mut() {
            ft.set_health(thruster, health).map_err(|e| e.to_string())?;
        }
        Ok(())
    }

    /// The health of the plant's thrusters, in the vehicle file's order.
    pub fn health(&self) -> &[ThrusterHealth] {
        &self.plant
    }

    /// The achievable τ per axis with the health the allocator knows of (fault-tolerant
    /// allocation), `None` if the vehicle has no fault-tolerant allocator.
    pub fn envelope(&self) -> Option<&TauEnvelope> {
        self.fault_tolerant.as_ref().map(ThrustAllocator::envelope)
    }

    fn any_fault(&self) -> bool {
        self.plant.iter().any(|h| *h != ThrusterHealth::Healthy)
    }

    /// Allocates `tau_cmd` (N, N·m), limits the forces over `dt` (s) and returns the report.
    pub fn command(&mut self, tau_cmd: &Vector4<f64>, dt: f64) -> &ThrustReport {
        let f = match &self.fault_tolerant {
            Some(ft) if self.use_fault_tolerant && self.any_fault() => ft.allocate(tau_cmd).forces,
            _ => self.allocator.allocate(tau_cmd),
        };
        self.command_forces_inner(*tau_cmd, f, dt)
    }

    /// Limits per-thruster commands `forces` (N) directly (e.g. from a driver) over `dt` (s).
    ///
    /// A vector of the wrong length is padded with 0 N or truncated.
    pub fn command_forces(&mut self, forces: &DVector<f64>, dt: f64) -> &ThrustReport {
        let n = self.allocator.thruster_count();
        let f = DVector::from_fn(n, |i, _| forces.get(i).copied().unwrap_or(0.0));
        let tau = self.allocator.generalized_force(&f);
        self.command_forces_inner(tau, f, dt)
    }

    fn command_forces_inner(
        &mut self,
        tau: Vector4<f64>,
        f: DVector<f64>,
        dt: f64,
    ) -> &ThrustReport {
        let LimitedThrust {
            mut forces,
            saturated,
            rate_limited,
        } = self.limiter.apply(&f, dt);
        if self.any_fault() {
            for (j, y) in forces.iter_mut().enumerate() {
                *y = self.plant[j].produced_force(*y, self.f_min[j], self.f_max[j]);
            }
        }
        let achieved_tau = self.allocator.generalized_force(&forces);
        self.last = ThrustReport {
            commanded_tau: tau,
            commanded_forces: f,
            forces,
            achieved_tau,
            saturated,
            rate_limited,
        };
        &self.last
    }

    /// The last report.
    pub fn last(&self) -> &ThrustReport {
        &self.last
    }

    /// The allocator.
    pub fn allocator(&self) -> &Allocator {
        &self.allocator
    }

    /// Sets every thruster back to 0 N.
    pub fn reset(&mut self) {
        let n = self.allocator.thruster_count();
        self.limiter.reset(&DVector::zeros(n));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use seaband_vehicles::builtin;

    fn settle(t: &mut ThrusterSystem, tau: &Vector4<f64>) -> Vector4<f64> {
        // Rate limits: command the same τ long enough for the outputs to settle.
        for _ in 0..2000 {
            t.command(tau, 0.01);
        }
        t.last().achieved_tau
    }

    #[test]
    fn a_dead_thruster_produces_nothing_and_the_others_make_up_for_it() {
        let model = builtin::argus_mini();
        let mut ft = ThrusterSystem::new(&model).unwrap();
        ft.fail(0, ThrusterHealth::Dead).unwrap();
        // Half the surge the five working thrusters can give on its own (the envelope),
        // plus heave from the untouched vertical pair: feasible, so reached exactly.
        let env = *ft.envelope().unwrap();
        let tau = Vector4::new(0.5 * env.max[0], 0.0, 30.0, 0.0);
        let mut healthy = ThrusterSystem::new(&model).unwrap();
        let before = settle(&mut healthy, &tau);
        assert!((before - tau).norm() < 1e-6, "{before}");

        let got = settle(&mut ft, &tau);
        assert_eq!(ft.last().forces[0], 0.0);
        assert!((got - tau).norm() < 1e-3 * tau.norm(), "FT: {got} vs {tau}");

        let mut plain = ThrusterSystem::new(&model).unwrap();
        plain.set_fault_tolerant(false);
        plain.fail(0, ThrusterHealth::Dead).unwrap();
        let lost = settle(&mut plain, &tau);
        assert_eq!(plain.last().forces[0], 0.0);
        assert!(
            (lost - tau).norm() > 10.0,
            "without FT the dead thruster's share is lost: {lost}"
        );
    }

    #[test]
    fn a_stuck_thruster_pushes_whatever_it_is_told() {
        let model = builtin::argus_mini();
        let mut t = ThrusterSystem::new(&model).unwrap();
        t.fail(1, ThrusterHealth::Stuck { force_n: 40.0 }).unwrap();
        for tau in [Vector4::zeros(), Vector4::new(-50.0, 0.0, 0.0, 0.0)] {
            settle(&mut t, &tau);
            assert_eq!(t.last().forces[1], 40.0);
        }
        // Open-loop thruster commands obey the plant's faults too.
        t.fail(2, ThrusterHealth::Degraded { fraction: 0.5 })
            .unwrap();
        let f = DVector::from_element(6, 100.0);
        for _ in 0..2000 {
            t.command_forces(&f, 0.01);
        }
        let y = &t.last().forces;
        assert_eq!(y[1], 40.0);
        assert!((y[2] - 0.5 * model.thrusters[2].f_max).abs() < 1e-9, "{y}");
        assert_eq!(y[0], 100.0);
    }

    #[test]
    fn a_dead_vertical_thruster_halves_the_heave_envelope() {
        let model = builtin::argus_mini();
        let mut t = ThrusterSystem::new(&model).unwrap();
        let before = *t.envelope().unwrap();
        t.fail(4, ThrusterHealth::Dead).unwrap();
        let after = *t.envelope().unwrap();
        assert!(
            (after.max[2] - before.max[2] / 2.0).abs() < 1e-3,
            "{after:?}"
        );
        assert!(
            (after.min[2] - before.min[2] / 2.0).abs() < 1e-3,
            "{after:?}"
        );
        // Beyond the halved envelope the heave is cut at it, surge untouched.
        let tau = Vector4::new(40.0, 0.0, 0.9 * before.max[2], 0.0);
        let got = settle(&mut t, &tau);
        assert!((got[2] - after.max[2]).abs() < 1e-3 * after.max[2], "{got}");
        assert!((got[0] - 40.0).abs() < 1e-3, "{got}");
    }

    #[test]
    fn a_bad_fault_is_an_error_and_changes_nothing() {
        let model = builtin::argus_mini();
        let mut t = ThrusterSystem::new(&model).unwrap();
        assert!(
            t.fail(6, ThrusterHealth::Dead)
                .unwrap_err()
                .contains("6 thrusters")
        );
        assert!(
            t.fail(0, ThrusterHealth::Degraded { fraction: 2.0 })
                .is_err()
        );
        assert!(t.health().iter().all(|h| *h == ThrusterHealth::Healthy));
    }
}
