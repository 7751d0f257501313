//! Fault-tolerant thrust allocation (issue 16 §2): the generalised force
//! `τ = [X, Y, Z, N]` asked for by the controller is re-allocated over the
//! thrusters that still work, with their limits, and the part of `τ` that
//! cannot be produced is reported.
//!
//! **The problem solved.** `B ∈ ℝ^{4×m}` is the allocation matrix of App. A
//! ([`VehicleModel::allocation_matrix`]), `f ∈ ℝ^m` the thruster forces (N).
//! Each thruster `j` has a range `[lo_j, hi_j]` from its limits and its
//! [`ThrusterHealth`]: healthy `[f_min, f_max]`; degraded to a fraction `a`,
//! `[a f_min, a f_max]`; dead `[0, 0]`; stuck at `F`, `[F, F]` (a known fixed
//! force the others must live with). The allocation is the box-constrained
//! least-squares problem
//!
//! ```text
//! f* = argmin  ‖W (B f − τ_d)‖² + ε s ‖f‖²    subject to  lo ≤ f ≤ hi
//! ```
//!
//! with `W = diag(w)` the axis weights ([`AllocatorParams::axis_weights`];
//! default `1 / capacity` per axis of the healthy vehicle, so an error is
//! measured as a fraction of what that axis can do), and a tiny
//! regularisation (`ε` = [`AllocatorParams::force_regularisation`], `s` the
//! mean diagonal of `BᵀW²B`) that makes the problem strictly convex and picks
//! the least-norm forces among those giving the same `τ`. When `τ_d` is
//! achievable and no limit binds, `f*` is the pseudo-inverse solution
//! `Bᵀ(BBᵀ)⁻¹τ_d` of App. A (to a relative `ε`, tested); when it is not, `f*`
//! gives the best achievable `τ` in the weighted sense — checked against a
//! brute-force search for every single-thruster loss of the Argus Mini and
//! the BlueROV2 (`tests/fault_allocation.rs`).
//!
//! **Why an active-set solver.** The alternative the issue names, a weighted
//! pseudo-inverse with redistribution (clip the thrusters that saturate,
//! fix them, re-solve the rest), is the first half of an active-set method
//! without the second: it never releases a thruster that was clipped too
//! early, so it can stop at a non-optimal point (e.g. when clipping one
//! thruster makes another one's bound inactive). The primal active-set
//! method for a strictly convex QP (Nocedal & Wright 2006, Alg. 16.3) adds
//! exactly that release step, using the sign of the bound's Lagrange
//! multiplier, and terminates at the exact optimum in finitely many steps.
//! With `m ≤ 12` thrusters each step is a Cholesky solve of at most 12×12 on
//! the stack: no allocation, no iteration to a tolerance, deterministic
//! (a fixed starting point, `f = 0` clamped into the box).
//!
//! **The envelope.** [`TauEnvelope`] is, per axis, the largest positive and
//! negative force or moment the thrusters can produce on that axis alone
//! (the other three axes zero) with the current health, found by bisection on
//! the solver's residual along the axis (the achievable set is convex, so
//! this is exact to the bisection tolerance). [`SpeedEnvelope`] turns it into
//! the steady speeds the model's damping allows, e.g. the highest steady
//! surge speed — what the guidance needs to lower its `U_max` (Sec. 4.1,
//! Eq. 26) when a thruster fails.
//!
//! **Fault-tolerant allocation off.** [`AllocationMode::PseudoInverse`] is
//! today's allocation: `f = Bᵀ(BBᵀ)⁻¹τ` over all thrusters, unaware of their
//! health ([`seaband_vehicles::Allocator`], the same code), clipped to the
//! limits; the health then decides what each thruster really produces.

use alloc::vec;
use alloc::vec::Vec;

use nalgebra::{DMatrix, DVector, Vector4};
use seaband_vehicles::{Allocator, VehicleModel};

use crate::error::AutopilotError;
use crate::math;
use crate::model::axis_force_limits;

/// Most thrusters a [`ThrustAllocator`] handles (the solver's work arrays
/// live on the stack).
pub const MAX_THRUSTERS: usize = 12;

/// The state of one thruster, as the allocation knows it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum ThrusterHealth {
    /// Produces what it is commanded within `[f_min, f_max]`.
    #[default]
    Healthy,
    /// Produces nothing.
    Dead,
    /// Produces `force_n` (N) whatever it is commanded.
    Stuck {
        /// The force it is stuck at (N), finite.
        force_n: f64,
    },
    /// Its limits are scaled to `[fraction f_min, fraction f_max]`.
    Degraded {
        /// Remaining fraction of the limits (−), in `[0, 1]`.
        fraction: f64,
    },
}

impl ThrusterHealth {
    /// Checks the numbers: a finite stuck force, a fraction in `[0, 1]`.
    pub fn validate(&self) -> Result<(), AutopilotError> {
        match *self {
            Self::Stuck { force_n } if !force_n.is_finite() => {
                Err(AutopilotError::InvalidParameter {
                    field: "ThrusterHealth::Stuck.force_n",
                    reason: alloc::format!("must be finite, got {force_n}"),
                })
            }
            Self::Degraded { fraction } if !(0.0..=1.0).contains(&fraction) => {
                Err(AutopilotError::InvalidParameter {
                    field: "ThrusterHealth::Degraded.fraction",
                    reason: alloc::format!("must be in [0, 1], got {fraction}"),
                })
            }
            _ => Ok(()),
        }
    }

    /// The range of forces `[lo, hi]` (N) the thruster can produce, given its
    /// healthy limits `f_min ≤ f_max` (N).
    pub fn force_range(&self, f_min: f64, f_max: f64) -> (f64, f64) {
        match *self {
            Self::Healthy => (f_min, f_max),
            Self::Dead => (0.0, 0.0),
            Self::Stuck { force_n } => (force_n, force_n),
            Self::Degraded { fraction } => (fraction * f_min, fraction * f_max),
        }
    }

    /// The force (N) the thruster produces when commanded `commanded` (N):
    /// the command clamped to [`Self::force_range`] (a non-finite command
    /// counts as 0 N). This is what a simulated faulty thruster does.
    pub fn produced_force(&self, commanded: f64, f_min: f64, f_max: f64) -> f64 {
        let (lo, hi) = self.force_range(f_min, f_max);
        let c = if commanded.is_finite() {
            commanded
        } else {
            0.0
        };
        c.max(lo).min(hi)
    }
}

/// Which allocation [`ThrustAllocator`] performs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AllocationMode {
    /// Box-constrained least squares over the working thrusters (module docs).
    #[default]
    FaultTolerant,
    /// Today's `f = Bᵀ(BBᵀ)⁻¹τ` over all thrusters, clipped to
    /// `[f_min, f_max]`, unaware of faults (fault-tolerant allocation off).
    PseudoInverse,
}

/// Options of [`ThrustAllocator`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllocatorParams {
    /// Allocation performed. Default [`AllocationMode::FaultTolerant`].
    pub mode: AllocationMode,
    /// Weights `w` of the τ error per axis `[X, Y, Z, N]` (1/N, 1/N, 1/N,
    /// 1/(N·m)), finite and `> 0`; only their ratios matter. `None` (default):
    /// `1 / capacity` of each axis of the healthy vehicle
    /// ([`crate::axis_force_limits`]), so errors count as fractions of what
    /// each axis can do.
    pub axis_weights: Option<Vector4<f64>>,
    /// Relative regularisation `ε` of `‖f‖²` (−), finite and `> 0`. Default
    /// `1e-9`: a tie-break between equally good force sets that changes the
    /// achieved τ by a relative `~ε`.
    pub force_regularisation: f64,
    /// Cap on active-set iterations per allocation (−), `≥ 1`. Default `64`
    /// (the solver needs at most a few times the number of thrusters).
    pub max_iterations: u32,
}

impl Default for AllocatorParams {
    fn default() -> Self {
        Self {
            mode: AllocationMode::FaultTolerant,
            axis_weights: None,
            force_regularisation: 1e-9,
            max_iterations: 64,
        }
    }
}

impl AllocatorParams {
    /// Checks the numbers.
    pub fn validate(&self) -> Result<(), AutopilotError> {
        if let Some(w) = self.axis_weights {
            crate::error::check_positive("AllocatorParams.axis_weights", w.as_slice())?;
        }
        crate::error::check_positive(
            "AllocatorParams.force_regularisation",
            &[self.force_regularisation],
        )?;
        if self.max_iterations == 0 {
            return Err(AutopilotError::InvalidParameter {
                field: "AllocatorParams.max_iterations",
                reason: "must be >= 1".into(),
            });
        }
        Ok(())
    }
}

/// Output of [`ThrustAllocator::allocate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Allocation {
    /// Commanded thruster forces (N), one per thruster, inside the range of
    /// each working thruster (for a dead or stuck thruster in
    /// [`AllocationMode::FaultTolerant`]: the force it produces); feed them to
    /// [`seaband_vehicles::ThrusterLimiter`].
    pub forces: DVector<f64>,
    /// Forces the thrusters produce under their health (N):
    /// [`ThrusterHealth::produced_force`] of `forces`.
    pub produced: DVector<f64>,
    /// Achieved generalised force `τ = B · produced` (N, N, N, N·m).
    pub tau: Vector4<f64>,
    /// `true` where a working thruster's command is at a bound of its range.
    pub at_limit: Vec<bool>,
    /// Active-set iterations used (0 for [`AllocationMode::PseudoInverse`]).
    pub iterations: u32,
    /// `false` if the solver hit [`AllocatorParams::max_iterations`] (the
    /// forces are then feasible but maybe not optimal).
    pub converged: bool,
}

impl Allocation {
    fn zeros(m: usize) -> Self {
        Self {
            forces: DVector::zeros(m),
            produced: DVector::zeros(m),
            tau: Vector4::zeros(),
            at_limit: vec![false; m],
            iterations: 0,
            converged: true,
        }
    }
}

/// The achievable generalised force per axis, given the thrusters' health.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TauEnvelope {
    /// Largest `[X, Y, Z, N]` (N, N·m) producible on each axis alone, the
    /// other three at zero.
    pub max: Vector4<f64>,
    /// Most negative `[X, Y, Z, N]` producible on each axis alone.
    pub min: Vector4<f64>,
    /// `τ = 0` is achievable: false when a stuck thruster's force cannot be
    /// cancelled (the vehicle cannot hold still). `[min, max]` of an axis
    /// then need not contain 0.
    pub hover_feasible: bool,
    /// Some force on this axis alone is achievable. False (with
    /// `max = min = 0`) when a stuck thruster's force on the other axes
    /// cannot be cancelled at any value of this one.
    pub axis_feasible: [bool; 4],
}

impl TauEnvelope {
    /// Symmetric per-axis limit `min(max, −min)`, clamped at `≥ 0` (N, N·m):
    /// e.g. a controller's output limit ([`crate::GstaParams::tau_max`]).
    /// Zero on an axis whose range does not contain 0.
    pub fn symmetric_limit(&self) -> Vector4<f64> {
        Vector4::from_fn(|i, _| self.max[i].min(-self.min[i]).max(0.0))
    }
}

/// Steady speeds allowed by the thrust envelope and the model's damping.
///
/// In steady straight motion on one axis `C(ν)ν = 0` and Eq. (1) reduces to
/// `d_lin u + d_quad u² = τ` (heave: `= Z − (B − W)`, the restoring force
/// of Eq. 1 included), solved by [`steady_speed`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedEnvelope {
    /// Highest steady forward surge speed (m/s).
    pub surge_forward_m_s: f64,
    /// Highest steady reverse surge speed, as a magnitude (m/s).
    pub surge_reverse_m_s: f64,
    /// Highest steady sway speed to starboard (m/s).
    pub sway_starboard_m_s: f64,
    /// Highest steady sway speed to port, as a magnitude (m/s).
    pub sway_port_m_s: f64,
    /// Highest steady descent speed (m/s, `w > 0`, z down).
    pub heave_down_m_s: f64,
    /// Highest steady ascent speed, as a magnitude (m/s).
    pub heave_up_m_s: f64,
    /// Highest steady yaw rate, clockwise seen from above (rad/s).
    pub yaw_rate_starboard_rad_s: f64,
    /// Highest steady yaw rate, counter-clockwise, as a magnitude (rad/s).
    pub yaw_rate_port_rad_s: f64,
}

impl SpeedEnvelope {
    /// The steady speeds of `model` (the nominal model, its damping and
    /// restoring force) under the forces of `envelope`.
    ///
    /// A guidance law can cap its `U_max` (Eq. 26) at a fraction of
    /// `surge_forward_m_s` when the envelope shrinks after a fault, keeping
    /// the remaining thrust as a margin for the controller.
    pub fn new(model: &VehicleModel, envelope: &TauEnvelope) -> Self {
        let (dl, dq) = (model.d_linear, model.d_quadratic);
        let gz = model.restoring()[2];
        let speed = |i: usize, force: f64| steady_speed(dl[i], dq[i], force);
        Self {
            surge_forward_m_s: speed(0, envelope.max[0]),
            surge_reverse_m_s: speed(0, -envelope.min[0]),
            sway_starboard_m_s: speed(1, envelope.max[1]),
            sway_port_m_s: speed(1, -envelope.min[1]),
            heave_down_m_s: speed(2, envelope.max[2] - gz),
            heave_up_m_s: speed(2, gz - envelope.min[2]),
            yaw_rate_starboard_rad_s: speed(3, envelope.max[3]),
            yaw_rate_port_rad_s: speed(3, -envelope.min[3]),
        }
    }
}

/// The steady speed `u ≥ 0` with `d_lin u + d_quad u² = force` (m/s or
/// rad/s for N or N·m, damping coefficients positive as in
/// [`VehicleModel::d_linear`]): `u = 2F / (d_lin + √(d_lin² + 4 d_quad F))`.
///
/// `0` for `force ≤ 0` or non-finite input; `f64::INFINITY` without damping.
/// For the Argus Mini (App. A) `X = 300 N` gives 0.6352 m/s.
pub fn steady_speed(d_linear: f64, d_quadratic: f64, force: f64) -> f64 {
    if !(force.is_finite() && d_linear.is_finite() && d_quadratic.is_finite()) || force <= 0.0 {
        return 0.0;
    }
    let (dl, dq) = (d_linear.max(0.0), d_quadratic.max(0.0));
    let den = dl + math::sqrt(dl * dl + 4.0 * dq * force);
    if den <= 0.0 {
        return f64::INFINITY;
    }
    2.0 * force / den
}

/// Where a variable of the active-set solver is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Slot {
    /// Not optimised: dead, stuck, or a range of zero width.
    Fixed,
    /// Free between its bounds.
    Free,
    /// Held at its lower bound.
    Lower,
    /// Held at its upper bound.
    Upper,
}

/// Thrust allocation with per-thruster health (module docs).
#[derive(Debug, Clone)]
pub struct ThrustAllocator {
    params: AllocatorParams,
    model_name: alloc::string::String,
    b: DMatrix<f64>,
    f_min: Vec<f64>,
    f_max: Vec<f64>,
    health: Vec<ThrusterHealth>,
    /// Squared weights, scaled so that `BᵀW²B` has mean diagonal 1.
    w2: Vector4<f64>,
    /// `H = BᵀW²B + ε I`, row-major `m × m`.
    h: Vec<f64>,
    pinv: Allocator,
    envelope: TauEnvelope,
}

impl ThrustAllocator {
    /// An allocator for the thrusters of `model`, all healthy.
    ///
    /// # Errors
    /// Invalid `params`; no thrusters, more than [`MAX_THRUSTERS`], limits
    /// that are NaN or with `f_min > f_max`; or a healthy vehicle that
    /// cannot produce every one of `[X, Y, Z, N]` (`BBᵀ` singular).
    pub fn new(model: &VehicleModel, params: AllocatorParams) -> Result<Self, AutopilotError> {
        params.validate()?;
        let m = model.thrusters.len();
        if m == 0 || m > MAX_THRUSTERS {
            return Err(AutopilotError::Model(alloc::format!(
                "thrust allocation needs 1 to {MAX_THRUSTERS} thrusters, the vehicle has {m}"
            )));
        }
        for (j, t) in model.thrusters.iter().enumerate() {
            if t.f_min.is_nan() || t.f_max.is_nan() || t.f_min > t.f_max {
                return Err(AutopilotError::Model(alloc::format!(
                    "thruster {j} ({}): limits [{}, {}] N are not an interval",
                    t.name,
                    t.f_min,
                    t.f_max
                )));
            }
        }
        let pinv =
            Allocator::new(model).map_err(|e| AutopilotError::Model(alloc::format!("{e}")))?;
        let b = model.allocation_matrix();
        let weights = match params.axis_weights {
            Some(w) => w,
            None => {
                let cap = axis_force_limits(model)?;
                cap.map(|c| {
                    if c.is_finite() && c > 0.0 {
                        1.0 / c
                    } else {
                        1.0
                    }
                })
            }
        };
        let raw_w2 = weights.component_mul(&weights);
        let mut trace = 0.0;
        for j in 0..m {
            for i in 0..4 {
                trace += raw_w2[i] * b[(i, j)] * b[(i, j)];
            }
        }
        let scale = trace / m as f64;
        if !(scale.is_finite() && scale > 0.0) {
            return Err(AutopilotError::Model(
                "the allocation matrix B is zero or not finite".into(),
            ));
        }
        let w2 = raw_w2 / scale;
        let mut h = vec![0.0; m * m];
        for r in 0..m {
            for c in 0..m {
                let mut s = 0.0;
                for i in 0..4 {
                    s += b[(i, r)] * w2[i] * b[(i, c)];
                }
                h[r * m + c] = s;
            }
            h[r * m + r] += params.force_regularisation;
        }
        let mut out = Self {
            params,
            model_name: model.name.clone(),
            b,
            f_min: model.thrusters.iter().map(|t| t.f_min).collect(),
            f_max: model.thrusters.iter().map(|t| t.f_max).collect(),
            health: vec![ThrusterHealth::Healthy; m],
            w2,
            h,
            pinv,
            envelope: TauEnvelope {
                max: Vector4::zeros(),
                min: Vector4::zeros(),
                hover_feasible: true,
                axis_feasible: [true; 4],
            },
        };
        out.envelope = out.compute_envelope();
        Ok(out)
    }

    /// The options.
    pub fn params(&self) -> &AllocatorParams {
        &self.params
    }

    /// Number of thrusters `m`.
    pub fn thruster_count(&self) -> usize {
        self.f_min.len()
    }

    /// The allocation matrix `B` (4 × m).
    pub fn matrix(&self) -> &DMatrix<f64> {
        &self.b
    }

    /// Switches between fault-tolerant and plain pseudo-inverse allocation.
    pub fn set_mode(&mut self, mode: AllocationMode) {
        self.params.mode = mode;
    }

    /// The health of every thruster, in the vehicle file's order.
    pub fn health(&self) -> &[ThrusterHealth] {
        &self.health
    }

    /// Sets the health of thruster `thruster` (index in the vehicle file's
    /// order) and recomputes the envelope.
    ///
    /// # Errors
    /// An index out of range or invalid numbers; the allocator is unchanged.
    pub fn set_health(
        &mut self,
        thruster: usize,
        health: ThrusterHealth,
    ) -> Result<(), AutopilotError> {
        health.validate()?;
        let m = self.thruster_count();
        let Some(slot) = self.health.get_mut(thruster) else {
            return Err(AutopilotError::InvalidInput {
                field: "thruster",
                reason: alloc::format!(
                    "thruster index {thruster} out of range for {:?} ({m} thrusters)",
                    self.model_name
                ),
            });
        };
        *slot = health;
        self.envelope = self.compute_envelope();
        Ok(())
    }

    /// Sets every thruster healthy again.
    pub fn reset_health(&mut self) {
        self.health.fill(ThrusterHealth::Healthy);
        self.envelope = self.compute_envelope();
    }

    /// The achievable τ per axis with the current health (fault-tolerant
    /// allocation; cached, recomputed by [`Self::set_health`]).
    pub fn envelope(&self) -> &TauEnvelope {
        &self.envelope
    }

    /// Allocates the demanded `tau_d` (N, N, N, N·m): commanded forces,
    /// produced forces and the achieved `τ`. Non-finite entries of `tau_d`
    /// count as zero, so no NaN leaves.
    pub fn allocate(&self, tau_d: &Vector4<f64>) -> Allocation {
        let mut out = Allocation::zeros(self.thruster_count());
        self.allocate_into(tau_d, &mut out);
        out
    }

    /// [`Self::allocate`] into `out`, reusing its buffers: no heap
    /// allocation in [`AllocationMode::FaultTolerant`] when `out` has the
    /// right length (it is resized otherwise).
    pub fn allocate_into(&self, tau_d: &Vector4<f64>, out: &mut Allocation) {
        let m = self.thruster_count();
        if out.forces.len() != m || out.produced.len() != m || out.at_limit.len() != m {
            *out = Allocation::zeros(m);
        }
        let tau = tau_d.map(|x| if x.is_finite() { x } else { 0.0 });
        match self.params.mode {
            AllocationMode::FaultTolerant => {
                let mut f = [0.0; MAX_THRUSTERS];
                let (iterations, converged) = self.solve(&tau, &mut f);
                out.forces.as_mut_slice().copy_from_slice(&f[..m]);
                out.iterations = iterations;
                out.converged = converged;
            }
            AllocationMode::PseudoInverse => {
                let f = self.pinv.allocate(&tau);
                for j in 0..m {
                    out.forces[j] = f[j].max(self.f_min[j]).min(self.f_max[j]);
                }
                out.iterations = 0;
                out.converged = true;
            }
        }
        for j in 0..m {
            let (lo, hi) = self.range(j);
            out.produced[j] =
                self.health[j].produced_force(out.forces[j], self.f_min[j], self.f_max[j]);
            out.at_limit[j] = lo < hi && (out.forces[j] <= lo || out.forces[j] >= hi);
        }
        out.tau = self.generalized_force(out.produced.as_slice());
    }

    /// `τ = B f` (N, N·m) for forces `f` (N); missing entries count as 0 N.
    pub fn generalized_force(&self, f: &[f64]) -> Vector4<f64> {
        let mut t = Vector4::zeros();
        for (j, fj) in f.iter().take(self.thruster_count()).enumerate() {
            for i in 0..4 {
                t[i] += self.b[(i, j)] * fj;
            }
        }
        t
    }

    /// The weighted error `‖W(τ − τ_d)‖` with the allocator's weights,
    /// normalised as in the module docs (−). The quantity the fault-tolerant
    /// allocation minimises (up to the `ε` term).
    pub fn weighted_error(&self, tau: &Vector4<f64>, tau_d: &Vector4<f64>) -> f64 {
        let e = tau - tau_d;
        math::sqrt((0..4).map(|i| self.w2[i] * e[i] * e[i]).sum::<f64>())
    }

    /// Range `[lo, hi]` (N) of thruster `j` under its health.
    fn range(&self, j: usize) -> (f64, f64) {
        self.health[j].force_range(self.f_min[j], self.f_max[j])
    }

    /// The primal active-set method (Nocedal & Wright 2006, Alg. 16.3) for
    /// `min ½ fᵀHf + gᵀf`, `lo ≤ f ≤ hi`, `g = −BᵀW²τ`. Returns
    /// (iterations, converged); `f` holds the forces.
    fn solve(&self, tau: &Vector4<f64>, f: &mut [f64; MAX_THRUSTERS]) -> (u32, bool) {
        let m = self.thruster_count();
        let h = &self.h;
        let mut g = [0.0; MAX_THRUSTERS];
        let mut lo = [0.0; MAX_THRUSTERS];
        let mut hi = [0.0; MAX_THRUSTERS];
        let mut slot = [Slot::Fixed; MAX_THRUSTERS];
        let mut g_scale = 0.0_f64;
        for j in 0..m {
            let mut s = 0.0;
            for i in 0..4 {
                s += self.b[(i, j)] * self.w2[i] * tau[i];
            }
            g[j] = -s;
            g_scale = g_scale.max(s.abs());
            let (l, u) = self.range(j);
            lo[j] = l;
            hi[j] = u;
            // Start at 0 N clamped into the range (feasible, deterministic).
            f[j] = 0.0_f64.max(l).min(u);
            slot[j] = if l >= u {
                Slot::Fixed
            } else if f[j] <= l {
                Slot::Lower
            } else if f[j] >= u {
                Slot::Upper
            } else {
                Slot::Free
            };
        }
        // Multiplier tolerance: far below any physical force, above round-off.
        let tol = 1e-12 * (1.0 + g_scale);
        let mut free = [0usize; MAX_THRUSTERS];
        let mut a = [0.0; MAX_THRUSTERS * MAX_THRUSTERS];
        let mut x = [0.0; MAX_THRUSTERS];
        let mut iterations = 0;
        while iterations < self.params.max_iterations {
            iterations += 1;
            // Equality-constrained subproblem on the free set:
            // H_FF x = −(g_F + H_F,rest f_rest).
            let mut k = 0;
            for (j, s) in slot[..m].iter().enumerate() {
                if *s == Slot::Free {
                    free[k] = j;
                    k += 1;
                }
            }
            for (r, &jr) in free[..k].iter().enumerate() {
                let mut rhs = -g[jr];
                for c in 0..m {
                    if slot[c] != Slot::Free {
                        rhs -= h[jr * m + c] * f[c];
                    }
                }
                x[r] = rhs;
                for (c, &jc) in free[..k].iter().enumerate() {
                    a[r * k + c] = h[jr * m + jc];
                }
            }
            if k > 0 && !cholesky_solve(&mut a[..k * k], k, &mut x[..k]) {
                return (iterations, false);
            }
            // Longest step towards x that stays in the box.
            let mut alpha = 1.0;
            let mut blocking: Option<(usize, Slot)> = None;
            for (r, &j) in free[..k].iter().enumerate() {
                let d = x[r] - f[j];
                if d > 0.0 && x[r] > hi[j] {
                    let t = (hi[j] - f[j]) / d;
                    if t < alpha {
                        alpha = t;
                        blocking = Some((j, Slot::Upper));
                    }
                } else if d < 0.0 && x[r] < lo[j] {
                    let t = (lo[j] - f[j]) / d;
                    if t < alpha {
                        alpha = t;
                        blocking = Some((j, Slot::Lower));
                    }
                }
            }
            for (r, &j) in free[..k].iter().enumerate() {
                f[j] = if alpha >= 1.0 {
                    x[r]
                } else {
                    f[j] + alpha * (x[r] - f[j])
                };
                f[j] = f[j].max(lo[j]).min(hi[j]);
            }
            if let Some((j, side)) = blocking {
                f[j] = if side == Slot::Upper { hi[j] } else { lo[j] };
                slot[j] = side;
                continue;
            }
            // Optimal on this working set: release the bound whose multiplier
            // has the wrong sign by the most, or stop (KKT holds).
            let mut release: Option<usize> = None;
            let mut worst = tol;
            for j in 0..m {
                let side = slot[j];
                if side != Slot::Lower && side != Slot::Upper {
                    continue;
                }
                let mut grad = g[j];
                for c in 0..m {
                    grad += h[j * m + c] * f[c];
                }
                // At the lower bound a negative gradient means raising f_j lowers the cost.
                let violation = if side == Slot::Lower { -grad } else { grad };
                if violation > worst {
                    worst = violation;
                    release = Some(j);
                }
            }
            match release {
                Some(j) => slot[j] = Slot::Free,
                None => return (iterations, true),
            }
        }
        (iterations, false)
    }

    /// Residual test of the envelope: does the fault-tolerant allocation of
    /// `s e_axis` produce it, to `tol` per axis (N, N·m)?
    fn achieves(&self, axis: usize, s: f64, tol: &Vector4<f64>) -> (bool, f64) {
        let mut tau_d = Vector4::zeros();
        tau_d[axis] = s;
        let mut f = [0.0; MAX_THRUSTERS];
        self.solve(&tau_d, &mut f);
        let tau = self.generalized_force(&f[..self.thruster_count()]);
        let e = tau - tau_d;
        let ok = (0..4).all(|i| e[i].abs() <= tol[i]);
        (ok, self.weighted_error(&tau, &tau_d))
    }

    fn compute_envelope(&self) -> TauEnvelope {
        let m = self.thruster_count();
        // Upper bound of |τ_i| over the box, and the tolerance per axis.
        let mut bound = Vector4::zeros();
        for j in 0..m {
            let (lo, hi) = self.range(j);
            let fmax = lo.abs().max(hi.abs());
            for i in 0..4 {
                bound[i] += self.b[(i, j)].abs() * fmax;
            }
        }
        let bound = bound.map(|u: f64| if u.is_finite() { u } else { 1e9 });
        let tol = bound.map(|u| 1e-7 * (1.0 + u));
        let (hover, _) = self.achieves(0, 0.0, &tol);
        let mut env = TauEnvelope {
            max: Vector4::zeros(),
            min: Vector4::zeros(),
            hover_feasible: hover,
            axis_feasible: [true; 4],
        };
        for axis in 0..4 {
            let u = bound[axis] + 1.0;
            // A feasible seed: 0 if τ = 0 is achievable, else the point of the
            // axis closest to the achievable set (golden section on the
            // convex residual).
            let seed = if hover {
                Some(0.0)
            } else {
                let (mut a, mut b) = (-u, u);
                let gr = 0.5 * (math::sqrt(5.0) - 1.0);
                for _ in 0..90 {
                    let c = b - gr * (b - a);
                    let d = a + gr * (b - a);
                    if self.achieves(axis, c, &tol).1 < self.achieves(axis, d, &tol).1 {
                        b = d;
                    } else {
                        a = c;
                    }
                }
                let s = 0.5 * (a + b);
                if self.achieves(axis, s, &tol).0 {
                    Some(s)
                } else {
                    env.axis_feasible[axis] = false;
                    None
                }
            };
            let Some(seed) = seed else { continue };
            for dir in [1.0, -1.0] {
                let (mut inside, mut outside) = (seed, dir * u);
                for _ in 0..60 {
                    let mid = 0.5 * (inside + outside);
                    if self.achieves(axis, mid, &tol).0 {
                        inside = mid;
                    } else {
                        outside = mid;
                    }
                    if (outside - inside).abs() <= 1e-9 * (1.0 + u) {
                        break;
                    }
                }
                if dir > 0.0 {
                    env.max[axis] = inside;
                } else {
                    env.min[axis] = inside;
                }
            }
        }
        env
    }
}

/// Solves `A x = b` in place for symmetric positive definite `A` (`k × k`,
/// row-major) by Cholesky; `false` if `A` is not positive definite.
fn cholesky_solve(a: &mut [f64], k: usize, b: &mut [f64]) -> bool {
    // A = L Lᵀ, L stored in the lower triangle of `a`.
    for j in 0..k {
        let mut d = a[j * k + j];
        for p in 0..j {
            d -= a[j * k + p] * a[j * k + p];
        }
        if !(d > 0.0 && d.is_finite()) {
            return false;
        }
        let l = math::sqrt(d);
        a[j * k + j] = l;
        for i in j + 1..k {
            let mut s = a[i * k + j];
            for p in 0..j {
                s -= a[i * k + p] * a[j * k + p];
            }
            a[i * k + j] = s / l;
        }
    }
    for i in 0..k {
        let mut s = b[i];
        for p in 0..i {
            s -= a[i * k + p] * b[p];
        }
        b[i] = s / a[i * k + i];
    }
    for i in (0..k).rev() {
        let mut s = b[i];
        for p in i + 1..k {
            s -= a[p * k + i] * b[p];
        }
        b[i] = s / a[i * k + i];
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use seaband_vehicles::builtin;

    #[test]
    fn defaults_are_pinned() {
        let p = AllocatorParams::default();
        assert_eq!(p.mode, AllocationMode::FaultTolerant);
        assert_eq!(p.axis_weights, None);
        assert_eq!(p.force_regularisation, 1e-9);
        assert_eq!(p.max_iterations, 64);
        assert_eq!(ThrusterHealth::default(), ThrusterHealth::Healthy);
        assert_eq!(AllocationMode::default(), AllocationMode::FaultTolerant);
    }

    #[test]
    fn steady_speed_matches_the_damping_balance_of_app_a() {
        // Issue 10: open-loop surge at X = 300 N settles at 0.6352 m/s.
        let m = builtin::argus_mini();
        let u = steady_speed(m.d_linear[0], m.d_quadratic[0], 300.0);
        assert!((u - 0.6352).abs() < 5e-5, "{u}");
        assert!((m.d_linear[0] * u + m.d_quadratic[0] * u * u - 300.0).abs() < 1e-9);
        assert_eq!(steady_speed(250.0, 350.0, -1.0), 0.0);
        assert_eq!(steady_speed(250.0, 350.0, f64::NAN), 0.0);
        assert_eq!(steady_speed(0.0, 0.0, 1.0), f64::INFINITY);
        assert!((steady_speed(10.0, 0.0, 5.0) - 0.5).abs() < 1e-15);
        // Zero thrust: the Argus sinks at the speed where damping balances
        // W − B = 0.91 N (issue 10: 5.14 mm/s).
        let env = TauEnvelope {
            max: Vector4::zeros(),
            min: Vector4::zeros(),
            hover_feasible: true,
            axis_feasible: [true; 4],
        };
        let s = SpeedEnvelope::new(&m, &env);
        assert!(
            (s.heave_down_m_s - 0.00514).abs() < 5e-5,
            "{}",
            s.heave_down_m_s
        );
        assert_eq!(s.heave_up_m_s, 0.0);
    }

    #[test]
    fn bad_input_is_a_typed_error_or_a_documented_safe_value() {
        let m = builtin::bluerov2();
        let mut a = ThrustAllocator::new(&m, AllocatorParams::default()).unwrap();
        assert!(a.set_health(6, ThrusterHealth::Dead).is_err());
        assert!(
            a.set_health(0, ThrusterHealth::Degraded { fraction: 1.5 })
                .is_err()
        );
        assert!(
            a.set_health(0, ThrusterHealth::Degraded { fraction: f64::NAN })
                .is_err()
        );
        assert!(
            a.set_health(
                0,
                ThrusterHealth::Stuck {
                    force_n: f64::INFINITY
                }
            )
            .is_err()
        );
        assert!(a.health().iter().all(|h| *h == ThrusterHealth::Healthy));
        let out = a.allocate(&Vector4::new(f64::NAN, 10.0, f64::INFINITY, 0.0));
        assert!(
            out.forces
                .iter()
                .chain(out.tau.iter())
                .all(|x| x.is_finite())
        );
        assert!((out.tau - Vector4::new(0.0, 10.0, 0.0, 0.0)).norm() < 1e-6);
        for bad in [
            AllocatorParams {
                force_regularisation: 0.0,
                ..Default::default()
            },
            AllocatorParams {
                axis_weights: Some(Vector4::new(1.0, -1.0, 1.0, 1.0)),
                ..Default::default()
            },
            AllocatorParams {
                max_iterations: 0,
                ..Default::default()
            },
        ] {
            assert!(ThrustAllocator::new(&m, bad).is_err());
        }
        let mut none = m.clone();
        none.thrusters.clear();
        assert!(ThrustAllocator::new(&none, AllocatorParams::default()).is_err());
        // Produced force of a faulty thruster.
        let h = ThrusterHealth::Degraded { fraction: 0.5 };
        assert_eq!(h.produced_force(100.0, -40.0, 50.0), 25.0);
        assert_eq!(ThrusterHealth::Dead.produced_force(10.0, -40.0, 50.0), 0.0);
        assert_eq!(
            ThrusterHealth::Stuck { force_n: 7.0 }.produced_force(f64::NAN, -40.0, 50.0),
            7.0
        );
        assert_eq!(
            ThrusterHealth::Healthy.produced_force(f64::NAN, -40.0, 50.0),
            0.0
        );
    }
}
