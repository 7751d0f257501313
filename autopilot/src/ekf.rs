//! The 12-state extended Kalman filter of Sec. 4.3 (after Candeloro et al.
//! 2012), with the tuning of Sec. 6.2.
//!
//! State `x = [η, ν, b] ∈ ℝ¹²`: `η = [x, y, z, ψ]` (m, rad, world NED),
//! `ν = [u, v, w, r]` (m/s, rad/s, body FRD) and `b ∈ ℝ⁴` slowly varying
//! forces (N, N, N, N·m) in the **world** frame (currents, tether, model
//! error). Process model:
//!
//! ```text
//! η̇ = J(ψ) ν                                                (Eq. 1–2)
//! ν̇ = M̂⁻¹( −D̂(ν)ν − Ĉ(ν)ν − ĝ + J(ψ)ᵀ b + τ̂ )
//! ḃ = −T_b⁻¹ b
//! ẋ = F(x) + E w,   E[w wᵀ] = Q δ(t − s)
//! ```
//!
//! The paper prints `T_b⁻¹ b`; with `T_b = diag(100, …)` positive that would
//! be an unstable bias, so we read it as the usual first-order Gauss–Markov
//! model `ḃ = −T_b⁻¹ b + w_b` (Fossen 2021, Ch. 13) and say so here.
//! `M̂, D̂, Ĉ, ĝ` come from a [`seaband_vehicles::VehicleModel`] (the
//! simulator's own model, or a perturbed copy, [`crate::ModelPerturbation`]).
//!
//! **Prediction.** At each step the Jacobian `A = ∂F/∂x` is evaluated about
//! the a-posteriori estimate `x̂_{k|k}` (central differences of `F`, so it
//! always matches the model code), and the system discretised over the step:
//! `Φ = I + A h + (A h)²/2`, `Q_d = ½(Φ G Φᵀ + G) h` with `G = E Q Eᵀ`. The
//! state itself is propagated with RK4 through the nonlinear `F`. Steps
//! longer than [`EkfParams::max_step_s`] are split.
//!
//! **Update.** `y = [x_usbl, y_usbl, z_pressure, ψ_compass, u_dvl, v_dvl,
//! w_dvl, r_gyro]`, `H = [I₈ 0]`. Measurements arrive asynchronously: each
//! [`Measurements`] holds whichever channels arrived; they are applied as
//! sequential group updates (exact for the diagonal `R`), USBL, depth,
//! compass, DVL, gyro. Heading innovations are wrapped to `(−π, π]`.
//! Covariance update in Joseph form `P⁺ = (I − KH)P(I − KH)ᵀ + KRKᵀ`, then
//! symmetrised; if `P` ever fails a Cholesky test it is repaired by clamping
//! its eigenvalues (reported in [`UpdateOutcome::covariance_repaired`]).
//!
//! **Gating.** Each group's normalised innovation squared
//! `NIS = νᵀ S⁻¹ ν` is compared with a chi-square threshold of its
//! dimension; the defaults ([`GateParams`]) are the 99.9 % quantiles
//! (10.83 for one channel, 13.82 for USBL's two, 16.27 for the DVL's three),
//! so a correct measurement is rejected once in a thousand. After
//! [`GateParams::max_consecutive_rejections`] rejections in a row of the same
//! group the next one is accepted regardless of its NIS, so a filter that has
//! drifted (e.g. after a long outage with an over-confident `P`) cannot lock
//! itself out.
//!
//! **USBL consensus** (issue 16). The NIS gate cannot reject a USBL outlier
//! of a few metres under the paper's tuning: `S = H P Hᵀ + R ⪰ R = 3 I m²`,
//! so the 99.9 % gate accepts every innovation shorter than
//! `√(13.82 · 3) = 6.4 m` even with `P = 0`, and once the DVL is lost the
//! Sec. 6.2 `Q` grows `P_xx` by several m² between fixes (the gate then
//! passes 10 m and more). By its own covariance the filter cannot tell a 5 m
//! outlier from a true 5 m error; and the old rule (accept the 4th fix after
//! 3 rejections) let an outlier burst in at will. What tells them apart is
//! the fixes themselves: a real position jump, or a filter that drifted
//! during an outage, gives fixes that agree *with each other*; outliers
//! (acoustic multipath, fish) scatter. So a USBL fix is fused only if it
//! agrees with at least [`UsblConsensus::min_agreeing`] (3) of the last
//! [`UsblConsensus::window`] (4) fixes, fused or rejected, that also agree
//! with each other. Two fixes agree when, each carried forward by the
//! estimate's dead-reckoned displacement since it was taken (the
//! predictions only, not the corrections), they lie within
//! `tolerance_m + drift_m_per_s · Δt` (2 m + 0.05 m/s × the time between
//! them). The tolerance comes from the sensor's precision (0.5 m per axis for
//! the Micro-Ranger 2 class, not the tuning `R`: two fixes then differ by
//! more than 2 m with probability 2 %), the drift is the dead-reckoning error
//! allowed between fixes. A fix within `tolerance_m` of the estimate needs
//! no consensus: it agrees with the fixes the estimate sums up (without this
//! shortcut, good fixes next to an outlier in the window were held 4 % of
//! the time, `sim/tests/ekf_acceptance.rs`). While fewer than
//! `min_agreeing` fixes are known (start, [`Ekf::reset`]) fixes are not
//! held back. The NIS gate still applies; after
//! `max_consecutive_rejections` a consistent fix is fused whatever its NIS,
//! an inconsistent one never. Consequences: a genuine jump, or the first
//! fixes after a long outage, are fused from the fourth consistent fix on
//! (the first three are held); one isolated outlier, or up to three, are
//! never fused unless within `tolerance_m` of the estimate; a burst of
//! outliers gets in only when four in a row fall within the agreement
//! distance of each other. 5 m outliers
//! lie on a circle around the truth, so that happens: in 7 of 200 simulated
//! bursts of ten (test `a_burst_of_random_outliers_does_not_capture_*`),
//! each time moving the estimate by at most the outlier's size, until the
//! good fixes re-acquire it four fixes later. A larger window or a smaller
//! `min_agreeing` lets more bursts in (2 of 4: 70 of 200), a tighter
//! tolerance holds good fixes back. This test is seaband's, not the paper's;
//! the paper names "sophisticated outlier detection modules" as future work
//! (Sec. 7).
//!
//! **Out-of-sequence measurements** (issue 10 §1.10). Each measurement is
//! fused at the time it was taken ([`Ekf::update_at`]), not when it arrives:
//! a USBL fix that arrives 1 s late describes where the vehicle *was*. We use
//! re-propagation from a stored history, the approach of ROS
//! `robot_localization` (Moore & Stouch 2014; its `smooth_lagged_data` and
//! `history_length` options: a measurement older than the filter's time is
//! inserted into the history, the filter goes back to the last state before
//! it and processes every measurement since again). The filter keeps, for
//! each prediction step of the last
//! [`HistoryParams::max_latency_s`] seconds, the state, covariance and
//! gating counters at the step's start, the step's `τ̂` and the measurements
//! fused during it. A late measurement is inserted at its time; the filter
//! restarts from the snapshot before it and re-runs the predictions (split
//! at the measurement's time) and every later measurement. The result is the
//! filter that would have run had every measurement arrived on time (tested
//! to the bit for fixes taken at a step boundary). The alternative, a direct
//! out-of-sequence update by retrodiction (Bar-Shalom 2002, "Update with
//! out-of-sequence measurements in tracking: exact solution"), is exact for
//! a linear model; for this nonlinear model with gating and several sensors
//! that can be late, re-propagation is simpler and keeps later gating
//! decisions consistent. The cost is one replay of at most
//! `max_latency_s` of predictions per late measurement; the memory is a
//! ring buffer of [`HistoryParams::max_steps`] steps allocated once, at
//! [`Ekf::new`] (no allocation per step while at most
//! [`HistoryParams::measurements_per_step`] groups arrive in one step).
//! Measurements older than the history are dropped and reported
//! ([`UpdateOutcome::too_old`]). Later measurements are re-gated during a
//! replay; only the late measurement's outcome is reported.

use alloc::collections::VecDeque;
use alloc::format;
use alloc::vec::Vec;

use nalgebra::{DMatrix, DVector, Matrix4, SMatrix, SVector, Vector4};
use seaband_vehicles::VehicleModel;

use crate::angle::wrap_angle;
use crate::error::{AutopilotError, check_dt, check_non_negative, check_positive};
use crate::math;
use crate::model::{check_model, nonlinear_terms};

/// 12-vector.
pub type Vector12 = SVector<f64, 12>;
/// 12×12 matrix.
pub type Matrix12 = SMatrix<f64, 12, 12>;
/// 8-vector (one entry per measurement channel).
pub type Vector8 = SVector<f64, 8>;

/// Innovation gates (chi-square thresholds on the NIS of each group).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GateParams {
    /// USBL `[x, y]` (2 dof). Default `13.82` (99.9 %).
    pub usbl: f64,
    /// Pressure depth (1 dof). Default `10.83`.
    pub depth: f64,
    /// Compass heading (1 dof). Default `10.83`.
    pub heading: f64,
    /// DVL `[u, v, w]` (3 dof). Default `16.27`.
    pub dvl: f64,
    /// Gyro yaw rate (1 dof). Default `10.83`.
    pub gyro: f64,
    /// After this many consecutive rejections of a group, accept the next
    /// one regardless (0 disables gating); for USBL only if the fix also
    /// passes [`GateParams::usbl_consensus`]. Default `3`.
    pub max_consecutive_rejections: u32,
    /// The USBL consensus test (module docs, *Gating*). Default
    /// [`UsblConsensus::default`].
    pub usbl_consensus: UsblConsensus,
}

/// The USBL consensus test: a fix is fused only if it agrees with at least
/// [`Self::min_agreeing`] of the last [`Self::window`] fixes (fused or not)
/// that also agree with each other, each carried forward to the new fix's time by the filter's dead-reckoned
/// displacement (module docs, *Gating*).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UsblConsensus {
    /// Earlier fixes compared with (−), at most [`USBL_CONSENSUS_MAX_WINDOW`].
    /// Default `4`.
    pub window: usize,
    /// Earlier fixes that must agree with the new one and with each other
    /// (−); `0` disables the test. Default `3`.
    pub min_agreeing: usize,
    /// Agreement distance between two fixes taken at the same time (m):
    /// about four standard deviations of the difference of two fixes of the
    /// Micro-Ranger 2 class (0.5 m per axis). Default `2.0`.
    pub tolerance_m: f64,
    /// Growth of the agreement distance with the time between the fixes
    /// (m/s): the dead-reckoning drift allowed between fixes. Default `0.05`.
    pub drift_m_per_s: f64,
}

/// Largest [`UsblConsensus::window`].
pub const USBL_CONSENSUS_MAX_WINDOW: usize = 8;

impl Default for UsblConsensus {
    fn default() -> Self {
        Self {
            window: 4,
            min_agreeing: 3,
            tolerance_m: 2.0,
            drift_m_per_s: 0.05,
        }
    }
}

impl UsblConsensus {
    /// The test switched off (every fix that passes the NIS gate is fused,
    /// and after [`GateParams::max_consecutive_rejections`] every fix).
    pub fn disabled() -> Self {
        Self {
            min_agreeing: 0,
            ..Self::default()
        }
    }
}

/// The last USBL fixes, for [`UsblConsensus`]: fixed size, no allocation.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct FixRing {
    /// `(t, z, dead-reckoned displacement at t)`, oldest overwritten first.
    fixes: [(f64, [f64; 2], [f64; 2]); USBL_CONSENSUS_MAX_WINDOW],
    len: usize,
    next: usize,
}

impl FixRing {
    fn push(&mut self, window: usize, fix: (f64, [f64; 2], [f64; 2])) {
        let w = window.clamp(1, USBL_CONSENSUS_MAX_WINDOW);
        if self.len > w {
            // The window shrank: keep the newest `w`.
            self.len = w;
        }
        self.fixes[self.next % w] = fix;
        self.next = (self.next + 1) % w;
        self.len = (self.len + 1).min(w);
    }

    fn iter(&self) -> impl Iterator<Item = &(f64, [f64; 2], [f64; 2])> {
        self.fixes.iter().take(self.len)
    }
}

impl Default for GateParams {
    fn default() -> Self {
        Self {
            usbl: 13.82,
            depth: 10.83,
            heading: 10.83,
            dvl: 16.27,
            gyro: 10.83,
            max_consecutive_rejections: 3,
            usbl_consensus: UsblConsensus::default(),
        }
    }
}

/// The history kept for out-of-sequence measurements (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HistoryParams {
    /// Oldest measurement fused, as an age relative to the filter's time
    /// (s), `≥ 0`; `0` disables the history (late measurements are then
    /// dropped as too old). Default `2.0` (the simulator accepts latencies up
    /// to 10 s: size it from the largest configured sensor latency).
    pub max_latency_s: f64,
    /// Prediction steps kept (−), `≥ 1` when the history is on; the buffer is
    /// allocated once. It must be at least one more than `max_latency_s` ×
    /// the prediction rate, or the oldest steps are dropped before
    /// `max_latency_s` (64 covers 2 s at up to 31.5 Hz). Default `64`. Each
    /// step takes 1.8 kB with 4 measurement slots (x86-64), so the default
    /// history is about 116 kB; on a microcontroller size it to the latency.
    pub max_steps: usize,
    /// Measurement groups per step kept without reallocating (−). Default
    /// `4` (one current group per step and a few late ones).
    pub measurements_per_step: usize,
}

impl Default for HistoryParams {
    fn default() -> Self {
        Self {
            max_latency_s: 2.0,
            max_steps: 64,
            measurements_per_step: 4,
        }
    }
}

impl HistoryParams {
    /// No history: every measurement is fused at the filter's current time
    /// or dropped.
    pub fn disabled() -> Self {
        Self {
            max_latency_s: 0.0,
            max_steps: 0,
            measurements_per_step: 0,
        }
    }

    fn enabled(&self) -> bool {
        self.max_latency_s > 0.0 && self.max_steps > 0
    }
}

/// EKF tuning. Vectors are diagonals in state order
/// `[x, y, z, ψ, u, v, w, r, b_x, b_y, b_z, b_N]` or channel order
/// `[x_usbl, y_usbl, z, ψ, u, v, w, r]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EkfParams {
    /// Bias time constants `T_b` (s). Field: `[100, 100, 100, 100]`.
    pub bias_time_constants_s: Vector4<f64>,
    /// Process-noise input matrix `E` diagonal (−). Field:
    /// `[1, 1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2]`.
    pub e_diag: Vector12,
    /// Process-noise intensity `Q` diagonal (state-derivative units² · s, i.e.
    /// the spectral density of `w`). Field: `[0.5, 0.5, 2, 2, 3, 3, 1, 2, 1, 1, 1, 1]`.
    pub q_diag: Vector12,
    /// Measurement-noise variances `R` diagonal (m², m², m², rad², (m/s)²×3,
    /// (rad/s)²). Field: `[3, 3, 1, 1, 1, 1, 5, 2]`.
    pub r_diag: Vector8,
    /// Initial standard deviations (state units). Default
    /// `[5, 5, 1, 0.5, 0.5, 0.5, 0.5, 0.2, 20, 20, 20, 5]`.
    pub initial_std: Vector12,
    /// Longest discretisation step (s); longer predictions are split. Default `0.1`.
    pub max_step_s: f64,
    /// Innovation gates.
    pub gate: GateParams,
    /// History for out-of-sequence measurements. Default
    /// [`HistoryParams::default`].
    pub history: HistoryParams,
}

impl EkfParams {
    /// The field tuning of Sec. 6.2: `T_b = diag(100, 100, 100, 100)`,
    /// `E = diag(1, 1, 1, 1, 2, …, 2)`, `Q = diag(0.5, 0.5, 2, 2, 3, 3, 1, 2,
    /// 1, 1, 1, 1)`, `R = diag(3, 3, 1, 1, 1, 1, 5, 2)`.
    ///
    /// These are the paper's tuning numbers, used as SI values. They are far
    /// more pessimistic than the sensors' real noise (a compass variance of
    /// 1 rad² is a 57° standard deviation), so with realistic sensors the
    /// filter is consistent only in the sense of being conservative; see
    /// the crate README for the NEES numbers.
    pub fn field() -> Self {
        Self {
            bias_time_constants_s: Vector4::repeat(100.0),
            e_diag: Vector12::from_column_slice(&[
                1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0,
            ]),
            q_diag: Vector12::from_column_slice(&[
                0.5, 0.5, 2.0, 2.0, 3.0, 3.0, 1.0, 2.0, 1.0, 1.0, 1.0, 1.0,
            ]),
            r_diag: Vector8::from_column_slice(&[3.0, 3.0, 1.0, 1.0, 1.0, 1.0, 5.0, 2.0]),
            initial_std: Vector12::from_column_slice(&[
                5.0, 5.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.2, 20.0, 20.0, 20.0, 5.0,
            ]),
            max_step_s: 0.1,
            gate: GateParams::default(),
            history: HistoryParams::default(),
        }
    }

    /// Continuous process-noise spectral density `G = E Q Eᵀ` (diagonal).
    pub fn process_noise_density(&self) -> Vector12 {
        self.e_diag
            .component_mul(&self.e_diag)
            .component_mul(&self.q_diag)
    }

    /// Checks finiteness and signs.
    pub fn validate(&self) -> Result<(), AutopilotError> {
        check_positive(
            "EkfParams.bias_time_constants_s",
            self.bias_time_constants_s.as_slice(),
        )?;
        check_non_negative("EkfParams.e_diag", self.e_diag.as_slice())?;
        check_non_negative("EkfParams.q_diag", self.q_diag.as_slice())?;
        check_positive("EkfParams.r_diag", self.r_diag.as_slice())?;
        check_positive("EkfParams.initial_std", self.initial_std.as_slice())?;
        check_positive("EkfParams.max_step_s", &[self.max_step_s])?;
        let g = self.gate;
        check_positive(
            "EkfParams.gate",
            &[g.usbl, g.depth, g.heading, g.dvl, g.gyro],
        )?;
        let c = g.usbl_consensus;
        check_non_negative(
            "EkfParams.gate.usbl_consensus",
            &[c.tolerance_m, c.drift_m_per_s],
        )?;
        if c.min_agreeing > 0 && !(1..=USBL_CONSENSUS_MAX_WINDOW).contains(&c.window) {
            return Err(AutopilotError::InvalidParameter {
                field: "EkfParams.gate.usbl_consensus.window",
                reason: "must be in 1..=8".into(),
            });
        }
        if c.min_agreeing > c.window {
            return Err(AutopilotError::InvalidParameter {
                field: "EkfParams.gate.usbl_consensus.min_agreeing",
                reason: "must be <= window".into(),
            });
        }
        check_non_negative(
            "EkfParams.history.max_latency_s",
            &[self.history.max_latency_s],
        )?;
        if self.history.max_latency_s > 0.0 && self.history.max_steps == 0 {
            return Err(AutopilotError::InvalidParameter {
                field: "EkfParams.history.max_steps",
                reason: "must be >= 1 when max_latency_s > 0".into(),
            });
        }
        Ok(())
    }
}

impl Default for EkfParams {
    /// [`EkfParams::field`].
    fn default() -> Self {
        Self::field()
    }
}

/// Measurements that arrived since the last update; `None` = not this time.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Measurements {
    /// USBL horizontal position `[x, y]` (m, NED).
    pub usbl_xy: Option<[f64; 2]>,
    /// Pressure depth `z` (m, positive down).
    pub depth: Option<f64>,
    /// Compass heading `ψ` (rad).
    pub heading: Option<f64>,
    /// DVL body velocity `[u, v, w]` (m/s, FRD).
    pub dvl_uvw: Option<[f64; 3]>,
    /// Gyro yaw rate `r` (rad/s).
    pub gyro_r: Option<f64>,
}

impl Measurements {
    /// `true` if no channel is present.
    pub fn is_empty(&self) -> bool {
        self.usbl_xy.is_none()
            && self.depth.is_none()
            && self.heading.is_none()
            && self.dvl_uvw.is_none()
            && self.gyro_r.is_none()
    }

    /// Channel by channel, `self`'s sample if present, otherwise `other`'s (the first
    /// sample wins when several groups arrive in one step).
    pub fn or(self, other: Measurements) -> Measurements {
        Measurements {
            usbl_xy: self.usbl_xy.or(other.usbl_xy),
            depth: self.depth.or(other.depth),
            heading: self.heading.or(other.heading),
            dvl_uvw: self.dvl_uvw.or(other.dvl_uvw),
            gyro_r: self.gyro_r.or(other.gyro_r),
        }
    }
}

/// A set of measurement groups.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ChannelSet {
    /// USBL `[x, y]`.
    pub usbl: bool,
    /// Pressure depth.
    pub depth: bool,
    /// Compass heading.
    pub heading: bool,
    /// DVL velocity.
    pub dvl: bool,
    /// Gyro yaw rate.
    pub gyro: bool,
}

impl ChannelSet {
    /// `true` if no group is set.
    pub fn is_empty(&self) -> bool {
        !(self.usbl || self.depth || self.heading || self.dvl || self.gyro)
    }

    /// The groups present in `m`.
    pub fn of(m: &Measurements) -> Self {
        Self {
            usbl: m.usbl_xy.is_some(),
            depth: m.depth.is_some(),
            heading: m.heading.is_some(),
            dvl: m.dvl_uvw.is_some(),
            gyro: m.gyro_r.is_some(),
        }
    }

    fn set(&mut self, g: Group) {
        match g {
            Group::Usbl => self.usbl = true,
            Group::Depth => self.depth = true,
            Group::Heading => self.heading = true,
            Group::Dvl => self.dvl = true,
            Group::Gyro => self.gyro = true,
        }
    }
}

/// What [`Ekf::update`] did with each channel group.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct UpdateOutcome {
    /// Groups fused into the estimate.
    pub used: ChannelSet,
    /// Groups rejected by the innovation gate.
    pub gated: ChannelSet,
    /// Groups ignored because a value was not finite.
    pub invalid: ChannelSet,
    /// NIS per group `[usbl, depth, heading, dvl, gyro]` (−), if present.
    pub nis: [Option<f64>; 5],
    /// `P` had to be repaired to stay positive definite.
    pub covariance_repaired: bool,
    /// Groups taken before the filter's time and fused at their own time by
    /// re-propagation (whether used or gated).
    pub late: ChannelSet,
    /// Groups older than the history, dropped.
    pub too_old: ChannelSet,
}

/// The estimate, split into its parts.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EkfState {
    /// `η = [x, y, z, ψ]` (m, rad), `ψ ∈ (−π, π]`.
    pub eta: Vector4<f64>,
    /// `ν = [u, v, w, r]` (m/s, rad/s).
    pub nu: Vector4<f64>,
    /// World-frame bias forces `b` (N, N, N, N·m).
    pub bias: Vector4<f64>,
}

impl EkfState {
    /// As one 12-vector `[η, ν, b]`.
    pub fn to_vector(&self) -> Vector12 {
        let mut x = Vector12::zeros();
        x.fixed_rows_mut::<4>(0).copy_from(&self.eta);
        x.fixed_rows_mut::<4>(4).copy_from(&self.nu);
        x.fixed_rows_mut::<4>(8).copy_from(&self.bias);
        x
    }

    /// From a 12-vector `[η, ν, b]` (heading wrapped).
    pub fn from_vector(x: &Vector12) -> Self {
        let mut eta: Vector4<f64> = x.fixed_rows::<4>(0).into_owned();
        eta[3] = wrap_angle(eta[3]);
        Self {
            eta,
            nu: x.fixed_rows::<4>(4).into_owned(),
            bias: x.fixed_rows::<4>(8).into_owned(),
        }
    }

    /// `self − truth` as a 12-vector, heading difference wrapped.
    pub fn error_to(&self, truth: &EkfState) -> Vector12 {
        let mut e = self.to_vector() - truth.to_vector();
        e[3] = wrap_angle(e[3]);
        e
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Group {
    Usbl,
    Depth,
    Heading,
    Dvl,
    Gyro,
}

impl Group {
    fn index(self) -> usize {
        self as usize
    }
}

/// Two times closer than this (s) are the same time: no prediction between.
const TIME_EPS_S: f64 = 1e-9;

/// What a replay restarts from.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Snapshot {
    x: Vector12,
    p: Matrix12,
    rejections: [u32; 5],
    nav: NavMemory,
}

/// What the USBL consensus test remembers: the prediction-only clock and
/// horizontal displacement of the estimate, and the last fixes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct NavMemory {
    clock_s: f64,
    dr_xy: [f64; 2],
    fixes: FixRing,
}

/// One prediction step of the history: the state at its start `t0_s`
/// (before any measurement taken at or after `t0_s`), its input, and the
/// measurements taken in `[t0_s, t0_s + dt_s)`, in time order.
#[derive(Debug, Clone)]
struct Step {
    t0_s: f64,
    start: Snapshot,
    /// `0` for the open (current) step.
    dt_s: f64,
    tau_hat: Vector4<f64>,
    measurements: Vec<(f64, Measurements)>,
}

/// The extended Kalman filter of Sec. 4.3.
#[derive(Debug, Clone)]
pub struct Ekf {
    params: EkfParams,
    model: VehicleModel,
    m_inv: Matrix4<f64>,
    x: Vector12,
    p: Matrix12,
    rejections: [u32; 5],
    nav: NavMemory,
    /// The filter's time (s): the sum of the predictions since the (re)start.
    time_s: f64,
    /// Oldest first; the last one is the open step at `time_s`. Empty when
    /// the history is disabled.
    history: VecDeque<Step>,
}

impl Ekf {
    /// A filter for `model` (the estimator's `M̂, D̂, Ĉ, ĝ`), starting at the
    /// origin with covariance `diag(initial_std²)`.
    pub fn new(model: &VehicleModel, params: EkfParams) -> Result<Self, AutopilotError> {
        params.validate()?;
        check_model(model)?;
        let m_inv = model
            .mass_matrix()
            .try_inverse()
            .ok_or_else(|| AutopilotError::Model("singular mass matrix".into()))?;
        let p0 = Matrix12::from_diagonal(&params.initial_std.component_mul(&params.initial_std));
        let h = params.history;
        let mut ekf = Self {
            params,
            model: model.clone(),
            m_inv,
            x: Vector12::zeros(),
            p: p0,
            rejections: [0; 5],
            nav: NavMemory::default(),
            time_s: 0.0,
            history: VecDeque::with_capacity(if h.enabled() { h.max_steps + 1 } else { 0 }),
        };
        ekf.restart_history();
        Ok(ekf)
    }

    fn snapshot(&self) -> Snapshot {
        Snapshot {
            x: self.x,
            p: self.p,
            rejections: self.rejections,
            nav: self.nav,
        }
    }

    fn restore(&mut self, s: &Snapshot) {
        self.x = s.x;
        self.p = s.p;
        self.rejections = s.rejections;
        self.nav = s.nav;
    }

    /// Clears the history and opens a step at the current time and state.
    fn restart_history(&mut self) {
        let h = self.params.history;
        if !h.enabled() {
            self.history.clear();
            return;
        }
        let mut step = self.history.pop_back().unwrap_or_else(|| Step {
            t0_s: 0.0,
            start: self.snapshot(),
            dt_s: 0.0,
            tau_hat: Vector4::zeros(),
            measurements: Vec::with_capacity(h.measurements_per_step),
        });
        self.history.clear();
        step.t0_s = self.time_s;
        step.start = self.snapshot();
        step.dt_s = 0.0;
        step.tau_hat = Vector4::zeros();
        step.measurements.clear();
        self.history.push_back(step);
    }

    /// Closes the open step with the prediction just made (`dt`, `tau_hat`),
    /// opens the next one and drops what is older than the history.
    fn record_prediction(&mut self, dt: f64, tau_hat: &Vector4<f64>) {
        let h = self.params.history;
        if !h.enabled() {
            return;
        }
        if let Some(open) = self.history.back_mut() {
            open.dt_s = dt;
            open.tau_hat = *tau_hat;
        }
        // Keep a step while a measurement inside it could still be accepted.
        let oldest_s = self.time_s - h.max_latency_s;
        let mut reuse = None;
        while let Some(front) = self.history.front() {
            let too_many = self.history.len() > h.max_steps;
            if too_many || front.t0_s + front.dt_s < oldest_s - TIME_EPS_S {
                reuse = self.history.pop_front();
            } else {
                break;
            }
        }
        let mut step = reuse.unwrap_or_else(|| Step {
            t0_s: 0.0,
            start: self.snapshot(),
            dt_s: 0.0,
            tau_hat: Vector4::zeros(),
            measurements: Vec::with_capacity(h.measurements_per_step),
        });
        step.t0_s = self.time_s;
        step.start = self.snapshot();
        step.dt_s = 0.0;
        step.tau_hat = Vector4::zeros();
        step.measurements.clear();
        self.history.push_back(step);
    }

    /// The filter's time (s): the start time plus every prediction's `dt`.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The oldest measurement time (s) that [`Self::update_at`] still fuses
    /// (`time_s` when the history is disabled).
    pub fn oldest_fusable_time_s(&self) -> f64 {
        match self.history.front() {
            Some(front) if self.params.history.enabled() => front
                .t0_s
                .max(self.time_s - self.params.history.max_latency_s),
            _ => self.time_s,
        }
    }

    /// Restarts at `state` and time `time_s` (s) with covariance
    /// `diag(initial_std²)`, and clears the history.
    pub fn reset_at(&mut self, time_s: f64, state: &EkfState) -> Result<(), AutopilotError> {
        if !time_s.is_finite() {
            return Err(AutopilotError::InvalidInput {
                field: "time_s",
                reason: "non-finite time".into(),
            });
        }
        self.reset(state)?;
        self.time_s = time_s;
        self.restart_history();
        Ok(())
    }

    /// The parameters.
    pub fn params(&self) -> &EkfParams {
        &self.params
    }

    /// The estimator's model.
    pub fn model(&self) -> &VehicleModel {
        &self.model
    }

    /// Restarts at `state` with covariance `diag(initial_std²)`.
    pub fn reset(&mut self, state: &EkfState) -> Result<(), AutopilotError> {
        let x = state.to_vector();
        if !x.iter().all(|v| v.is_finite()) {
            return Err(AutopilotError::InvalidInput {
                field: "state",
                reason: "non-finite state".into(),
            });
        }
        self.x = EkfState::from_vector(&x).to_vector();
        let s = self.params.initial_std;
        self.p = Matrix12::from_diagonal(&s.component_mul(&s));
        self.rejections = [0; 5];
        self.nav = NavMemory::default();
        self.restart_history();
        Ok(())
    }

    /// The current estimate.
    pub fn state(&self) -> EkfState {
        EkfState::from_vector(&self.x)
    }

    /// The estimate as a 12-vector.
    pub fn state_vector(&self) -> &Vector12 {
        &self.x
    }

    /// The error covariance `P` (state units²).
    pub fn covariance(&self) -> &Matrix12 {
        &self.p
    }

    /// Standard deviations `√diag(P)` (state units).
    pub fn std_dev(&self) -> Vector12 {
        self.p.diagonal().map(|v| math::sqrt(v.max(0.0)))
    }

    /// Normalised estimation error squared `eᵀ P⁻¹ e` against `truth` (−):
    /// for a consistent filter its mean is 12. `None` if `P` is singular.
    pub fn nees(&self, truth: &EkfState) -> Option<f64> {
        let e = self.state().error_to(truth);
        let chol = self.p.cholesky()?;
        Some(e.dot(&chol.solve(&e)))
    }

    /// The process model `F(x)` with input `tau` (N, N·m).
    pub fn dynamics(&self, x: &Vector12, tau: &Vector4<f64>) -> Vector12 {
        let psi = x[3];
        let (s, c) = math::sin_cos(psi);
        let nu: Vector4<f64> = x.fixed_rows::<4>(4).into_owned();
        let b: Vector4<f64> = x.fixed_rows::<4>(8).into_owned();
        let eta_dot = Vector4::new(c * nu[0] - s * nu[1], s * nu[0] + c * nu[1], nu[2], nu[3]);
        // J(ψ)ᵀ b: world-frame bias into the body frame.
        let b_body = Vector4::new(c * b[0] + s * b[1], -s * b[0] + c * b[1], b[2], b[3]);
        let nu_dot = self.m_inv * (tau + b_body - nonlinear_terms(&self.model, &nu));
        let b_dot = -b.component_div(&self.params.bias_time_constants_s);
        let mut out = Vector12::zeros();
        out.fixed_rows_mut::<4>(0).copy_from(&eta_dot);
        out.fixed_rows_mut::<4>(4).copy_from(&nu_dot);
        out.fixed_rows_mut::<4>(8).copy_from(&b_dot);
        out
    }

    /// Jacobian `A = ∂F/∂x` at `x` (central differences).
    pub fn jacobian(&self, x: &Vector12, tau: &Vector4<f64>) -> Matrix12 {
        let mut a = Matrix12::zeros();
        for j in 0..12 {
            let h = 1e-6 * x[j].abs().max(1.0);
            let mut xp = *x;
            let mut xm = *x;
            xp[j] += h;
            xm[j] -= h;
            let col = (self.dynamics(&xp, tau) - self.dynamics(&xm, tau)) / (2.0 * h);
            a.set_column(j, &col);
        }
        a
    }

    /// Time update over `dt` (s) with the estimated control force `tau_hat`
    /// (N, N·m; e.g. from the thrusters' measured RPM, Sec. 4.3). Advances
    /// [`Self::time_s`] by `dt` and records the step in the history.
    ///
    /// Bad input is an error and leaves the filter unchanged.
    pub fn predict(&mut self, dt: f64, tau_hat: &Vector4<f64>) -> Result<(), AutopilotError> {
        self.propagate(dt, tau_hat)?;
        self.time_s += dt;
        self.record_prediction(dt, tau_hat);
        Ok(())
    }

    /// Time update to the caller's clock: [`Self::predict`] over
    /// `time_s − `[`Self::time_s`], after which [`Self::time_s`] is `time_s`
    /// exactly. A loop whose clock is `k·dt` should step the filter with this
    /// rather than with `predict(dt)`: the sum of `dt`s drifts from `k·dt`
    /// (at `dt = 0.1 s` by more than a nanosecond after ~5100 s), and once the
    /// filter's clock is ahead of the samples' time stamps by more than that,
    /// [`Self::update_at`] drops every sample as older than the filter (all of
    /// them, without a history).
    ///
    /// `time_s` must be later than [`Self::time_s`]; bad input is an error and
    /// leaves the filter unchanged.
    pub fn predict_to(
        &mut self,
        time_s: f64,
        tau_hat: &Vector4<f64>,
    ) -> Result<(), AutopilotError> {
        let dt = time_s - self.time_s;
        if !time_s.is_finite() || !dt.is_finite() || dt <= 0.0 {
            return Err(AutopilotError::InvalidInput {
                field: "time_s",
                reason: format!(
                    "must be finite and later than the filter's time {} s, got {time_s}",
                    self.time_s
                ),
            });
        }
        self.propagate(dt, tau_hat)?;
        self.time_s = time_s;
        self.record_prediction(dt, tau_hat);
        Ok(())
    }

    /// The numerical time update of [`Self::predict`], without the clock and
    /// the history.
    fn propagate(&mut self, dt: f64, tau_hat: &Vector4<f64>) -> Result<(), AutopilotError> {
        check_dt(dt)?;
        if !tau_hat.iter().all(|v| v.is_finite()) {
            return Err(AutopilotError::InvalidInput {
                field: "tau_hat",
                reason: "non-finite force".into(),
            });
        }
        let n = math::ceil(dt / self.params.max_step_s).max(1.0) as usize;
        let h = dt / n as f64;
        let g = Matrix12::from_diagonal(&self.params.process_noise_density());
        let (x0, p0) = (self.x, self.p);
        for _ in 0..n {
            // Linearise about the current (a-posteriori for the first sub-step) estimate.
            let a = self.jacobian(&self.x, tau_hat) * h;
            let phi = Matrix12::identity() + a + a * a * 0.5;
            let qd = (phi * g * phi.transpose() + g) * (0.5 * h);
            // RK4 on the nonlinear model.
            let k1 = self.dynamics(&self.x, tau_hat);
            let k2 = self.dynamics(&(self.x + k1 * (0.5 * h)), tau_hat);
            let k3 = self.dynamics(&(self.x + k2 * (0.5 * h)), tau_hat);
            let k4 = self.dynamics(&(self.x + k3 * h), tau_hat);
            self.x += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (h / 6.0);
            self.x[3] = wrap_angle(self.x[3]);
            self.p = phi * self.p * phi.transpose() + qd;
            self.symmetrise();
        }
        self.make_spd();
        if !self.is_finite() {
            self.x = x0;
            self.p = p0;
            return Err(AutopilotError::InvalidInput {
                field: "tau_hat/dt",
                reason: "prediction diverged; filter left unchanged".into(),
            });
        }
        self.nav.clock_s += dt;
        self.nav.dr_xy[0] += self.x[0] - x0[0];
        self.nav.dr_xy[1] += self.x[1] - x0[1];
        Ok(())
    }

    /// The USBL consensus test (module docs, *Gating*) for a fix `z` taken
    /// now; records the fix. `true` if it agrees with enough earlier fixes
    /// (or the test is off, or fewer earlier fixes are known than needed).
    fn usbl_consensus(&mut self, z: [f64; 2]) -> bool {
        let c = self.params.gate.usbl_consensus;
        let nav = self.nav;
        // Two fixes agree if, each carried forward by the dead-reckoned
        // displacement since it was taken, they are close.
        let agree = |a: &(f64, [f64; 2], [f64; 2]), b: &(f64, [f64; 2], [f64; 2])| {
            let dx = (a.1[0] - a.2[0]) - (b.1[0] - b.2[0]);
            let dy = (a.1[1] - a.2[1]) - (b.1[1] - b.2[1]);
            let d_max = c.tolerance_m + c.drift_m_per_s * (a.0 - b.0).abs();
            dx * dx + dy * dy <= d_max * d_max
        };
        let new_fix = (nav.clock_s, z, nav.dr_xy);
        let mut agreeing = [new_fix; USBL_CONSENSUS_MAX_WINDOW];
        let mut n = 0;
        for f in nav.fixes.iter().filter(|f| agree(&new_fix, f)) {
            agreeing[n] = *f;
            n += 1;
        }
        // `min_agreeing` of them that also agree with each other (at most
        // 2⁸ subsets).
        let (ix, iy) = (z[0] - self.x[0], z[1] - self.x[1]);
        let innovation_sq = ix * ix + iy * iy;
        let consistent = c.min_agreeing == 0
            || nav.fixes.len < c.min_agreeing
            || innovation_sq <= c.tolerance_m * c.tolerance_m
            || (n >= c.min_agreeing
                && (0u32..(1 << n)).any(|mask| {
                    mask.count_ones() as usize >= c.min_agreeing
                        && (0..n).all(|i| {
                            mask & (1 << i) == 0
                                || (i + 1..n).all(|j| {
                                    mask & (1 << j) == 0 || agree(&agreeing[i], &agreeing[j])
                                })
                        })
                }));
        if c.min_agreeing > 0 {
            self.nav.fixes.push(c.window, new_fix);
        }
        consistent
    }

    /// Measurement update with whichever channels arrived, all taken now
    /// (at [`Self::time_s`]): [`Self::update_at`] at the filter's time.
    pub fn update(&mut self, m: &Measurements) -> UpdateOutcome {
        self.update_at(self.time_s, m)
    }

    /// Measurement update with channels all taken at `time_s` (s, on the
    /// filter's clock, [`Self::time_s`]).
    ///
    /// * `time_s` at or after the filter's time (within 1 ns, or later: a
    ///   clock ahead of the filter's): fused now, as [`Self::update`].
    /// * Earlier, but not older than [`Self::oldest_fusable_time_s`]: fused
    ///   at `time_s` by re-propagation from the history (module docs);
    ///   the groups are reported in [`UpdateOutcome::late`].
    /// * Older, or a non-finite `time_s`: dropped, reported in
    ///   [`UpdateOutcome::too_old`] (non-finite: [`UpdateOutcome::invalid`]).
    pub fn update_at(&mut self, time_s: f64, m: &Measurements) -> UpdateOutcome {
        if !time_s.is_finite() {
            return UpdateOutcome {
                invalid: ChannelSet::of(m),
                ..UpdateOutcome::default()
            };
        }
        if time_s >= self.time_s - TIME_EPS_S {
            let out = self.fuse(m);
            if let Some(open) = self.history.back_mut() {
                open.measurements.push((self.time_s, *m));
            }
            return out;
        }
        if !self.params.history.enabled() || time_s < self.oldest_fusable_time_s() - TIME_EPS_S {
            return UpdateOutcome {
                too_old: ChannelSet::of(m),
                ..UpdateOutcome::default()
            };
        }
        // The step that contains `time_s` (the open step starts at the
        // filter's time, so it is a closed one).
        let Some(k) = self
            .history
            .iter()
            .rposition(|s| s.t0_s <= time_s + TIME_EPS_S)
        else {
            return UpdateOutcome {
                too_old: ChannelSet::of(m),
                ..UpdateOutcome::default()
            };
        };
        let pos = {
            let ms = &self.history[k].measurements;
            ms.iter()
                .position(|(t, _)| *t > time_s + TIME_EPS_S)
                .unwrap_or(ms.len())
        };
        let t_insert = time_s.max(self.history[k].t0_s);
        self.history[k].measurements.insert(pos, (t_insert, *m));
        let mut out = self.replay_from(k, pos);
        out.late = ChannelSet::of(m);
        out
    }

    /// Re-runs the history from the start of step `k`; returns the outcome
    /// of measurement `target` of step `k`.
    fn replay_from(&mut self, k: usize, target: usize) -> UpdateOutcome {
        let start = self.history[k].start;
        self.restore(&start);
        let mut result = UpdateOutcome::default();
        let mut steps = core::mem::take(&mut self.history);
        for (i, step) in steps.iter_mut().enumerate().skip(k) {
            if i > k {
                step.start = self.snapshot();
            }
            let mut t = step.t0_s;
            for (j, (tm, mm)) in step.measurements.iter().enumerate() {
                if *tm - t > TIME_EPS_S {
                    // Bad input was rejected when the step was first run.
                    let _ = self.propagate(*tm - t, &step.tau_hat);
                    t = *tm;
                }
                let o = self.fuse(mm);
                if i == k && j == target {
                    result = o;
                }
            }
            // The rest of the step; exactly the recorded `dt` when it was not
            // split (`t0 + dt − t0` need not round to `dt`).
            let rest = if t == step.t0_s {
                step.dt_s
            } else {
                step.dt_s - (t - step.t0_s)
            };
            if step.dt_s > 0.0 && rest > TIME_EPS_S {
                let _ = self.propagate(rest, &step.tau_hat);
            }
        }
        self.history = steps;
        result
    }

    /// The measurement update of [`Self::update`], on the current state.
    fn fuse(&mut self, m: &Measurements) -> UpdateOutcome {
        let mut out = UpdateOutcome::default();
        let r = self.params.r_diag;
        let gate = self.params.gate;
        if let Some(z) = m.usbl_xy {
            self.update_group(Group::Usbl, &[0, 1], &z, &[r[0], r[1]], gate.usbl, &mut out);
        }
        if let Some(z) = m.depth {
            self.update_group(Group::Depth, &[2], &[z], &[r[2]], gate.depth, &mut out);
        }
        if let Some(z) = m.heading {
            self.update_group(Group::Heading, &[3], &[z], &[r[3]], gate.heading, &mut out);
        }
        if let Some(z) = m.dvl_uvw {
            self.update_group(
                Group::Dvl,
                &[4, 5, 6],
                &z,
                &[r[4], r[5], r[6]],
                gate.dvl,
                &mut out,
            );
        }
        if let Some(z) = m.gyro_r {
            self.update_group(Group::Gyro, &[7], &[z], &[r[7]], gate.gyro, &mut out);
        }
        out
    }

    fn update_group(
        &mut self,
        group: Group,
        idx: &[usize],
        z: &[f64],
        r: &[f64],
        threshold: f64,
        out: &mut UpdateOutcome,
    ) {
        if !z.iter().all(|v| v.is_finite()) {
            out.invalid.set(group);
            return;
        }
        let d = idx.len();
        let mut h = DMatrix::<f64>::zeros(d, 12);
        let mut innov = DVector::<f64>::zeros(d);
        for (row, &i) in idx.iter().enumerate() {
            h[(row, i)] = 1.0;
            innov[row] = z[row] - self.x[i];
            if i == 3 {
                innov[row] = wrap_angle(innov[row]);
            }
        }
        let p = DMatrix::<f64>::from_column_slice(12, 12, self.p.as_slice());
        let rm = DMatrix::<f64>::from_diagonal(&DVector::from_column_slice(r));
        let s = &h * &p * h.transpose() + &rm;
        let Some(s_chol) = s.clone().cholesky() else {
            out.invalid.set(group);
            return;
        };
        let nis = innov.dot(&s_chol.solve(&innov));
        out.nis[group.index()] = Some(nis);
        let k_idx = group.index();
        let max_rej = self.params.gate.max_consecutive_rejections;
        let consistent = group != Group::Usbl || self.usbl_consensus([z[0], z[1]]);
        let nis_rejects = nis > threshold && self.rejections[k_idx] < max_rej;
        if max_rej > 0 && (nis_rejects || !consistent) {
            self.rejections[k_idx] = self.rejections[k_idx].saturating_add(1);
            out.gated.set(group);
            return;
        }
        self.rejections[k_idx] = 0;
        // K = P Hᵀ S⁻¹
        let pht = &p * h.transpose();
        let k = s_chol.solve(&pht.transpose()).transpose();
        let dx = &k * &innov;
        let ikh = DMatrix::<f64>::identity(12, 12) - &k * &h;
        let p_new = &ikh * &p * ikh.transpose() + &k * &rm * k.transpose();
        let x_prev = self.x;
        let p_prev = self.p;
        for i in 0..12 {
            self.x[i] += dx[i];
        }
        self.x[3] = wrap_angle(self.x[3]);
        self.p = Matrix12::from_column_slice(p_new.as_slice());
        self.symmetrise();
        if self.make_spd() {
            out.covariance_repaired = true;
        }
        if !self.is_finite() {
            self.x = x_prev;
            self.p = p_prev;
            out.invalid.set(group);
            return;
        }
        out.used.set(group);
    }

    fn symmetrise(&mut self) {
        self.p = (self.p + self.p.transpose()) * 0.5;
    }

    /// Makes `P` symmetric positive definite; returns `true` if it had to
    /// change more than symmetrisation.
    fn make_spd(&mut self) -> bool {
        self.symmetrise();
        if self.p.cholesky().is_some() {
            return false;
        }
        let eig = self.p.symmetric_eigen();
        let scale = (self.p.trace().abs() / 12.0).max(1e-12);
        let vals = eig.eigenvalues.map(|l| {
            if l.is_finite() {
                l.max(1e-9 * scale)
            } else {
                scale
            }
        });
        self.p = eig.eigenvectors * Matrix12::from_diagonal(&vals) * eig.eigenvectors.transpose();
        self.symmetrise();
        true
    }

    fn is_finite(&self) -> bool {
        self.x.iter().all(|v| v.is_finite()) && self.p.iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use seaband_vehicles::builtin;

    fn filter() -> Ekf {
        Ekf::new(&builtin::argus_mini(), EkfParams::field()).unwrap()
    }

    /// Issue 16 §4 (soak): a loop at `t = k·0.01 s` with a 10 Hz filter and no
    /// history (no latency). Stepped by `predict(0.1)`, the filter's clock runs
    /// ahead of `t` by more than 1 ns from t ≈ 5094 s and every sample stamped
    /// with `t` is dropped as too old; `predict_to(t)` keeps the clocks equal.
    #[test]
    fn a_filter_stepped_to_the_loop_clock_fuses_samples_stamped_with_it_after_hours() {
        let mut params = EkfParams::field();
        params.history = HistoryParams::disabled();
        let mut summed = Ekf::new(&builtin::argus_mini(), params).unwrap();
        let mut to_clock = summed.clone();
        let (dt, every) = (0.01, 10usize);
        let tau = Vector4::zeros();
        let fix = Measurements {
            depth: Some(0.0),
            ..Measurements::default()
        };
        let mut first_dropped_summed = None;
        for k in (every..=52_000 * every).step_by(every) {
            let t = k as f64 * dt;
            summed.predict(dt * every as f64, &tau).unwrap();
            to_clock.predict_to(t, &tau).unwrap();
            assert_eq!(to_clock.time_s(), t);
            if t >= 5000.0 {
                let out = to_clock.update_at(t, &fix);
                assert!(!out.too_old.depth, "dropped at t = {t} s");
                if first_dropped_summed.is_none() && summed.update_at(t, &fix).too_old.depth {
                    first_dropped_summed = Some(t);
                }
            }
        }
        // The mechanism the soak hit: the summed clock does drift past the tolerance.
        assert!(first_dropped_summed.is_some_and(|t| t > 5000.0 && t < 5200.0));
        // Bad times are errors that leave the filter unchanged.
        let before = to_clock.time_s();
        assert!(to_clock.predict_to(before, &tau).is_err());
        assert!(to_clock.predict_to(f64::NAN, &tau).is_err());
        assert_eq!(to_clock.time_s(), before);
    }

    #[test]
    fn jacobian_matches_hand_derived_entries() {
        let ekf = filter();
        let model = builtin::argus_mini();
        let (psi, u, v, w, r) = (0.7_f64, 0.3, -0.1, 0.05, 0.02);
        let mut x = Vector12::zeros();
        x[3] = psi;
        x[4] = u;
        x[5] = v;
        x[6] = w;
        x[7] = r;
        x[8] = 10.0;
        x[9] = -5.0;
        let a = ekf.jacobian(&x, &Vector4::zeros());
        let (s, c) = psi.sin_cos();
        // Kinematics: ∂ẋ/∂ψ = −u sinψ − v cosψ, ∂ẏ/∂ψ = u cosψ − v sinψ, ∂η̇/∂ν = J(ψ).
        assert!((a[(0, 3)] - (-u * s - v * c)).abs() < 1e-7);
        assert!((a[(1, 3)] - (u * c - v * s)).abs() < 1e-7);
        assert!((a[(0, 4)] - c).abs() < 1e-9 && (a[(0, 5)] + s).abs() < 1e-9);
        assert!((a[(2, 6)] - 1.0).abs() < 1e-9 && (a[(3, 7)] - 1.0).abs() < 1e-9);
        // Surge: ∂u̇/∂u = −(X_u + 2 X_|u|u |u|)/m11 (Coriolis has no u-term in row 0).
        let m = model.mass_matrix();
        let expected = -(model.d_linear[0] + 2.0 * model.d_quadratic[0] * u) / m[(0, 0)];
        assert!(
            (a[(4, 4)] - expected).abs() < 1e-6,
            "{} vs {expected}",
            a[(4, 4)]
        );
        // Bias enters through J(ψ)ᵀ: ∂u̇/∂b_x = cosψ / m11, ∂v̇/∂b_x = −sinψ / m22.
        assert!((a[(4, 8)] - c / m[(0, 0)]).abs() < 1e-9);
        assert!((a[(5, 8)] + s / m[(1, 1)]).abs() < 1e-9);
        // Bias decay: ∂ḃ/∂b = −1/T_b.
        assert!((a[(8, 8)] + 0.01).abs() < 1e-9);
    }

    #[test]
    fn heading_innovation_is_wrapped() {
        let mut ekf = filter();
        let mut st = ekf.state();
        st.eta[3] = 179f64.to_radians();
        ekf.reset(&st).unwrap();
        let out = ekf.update(&Measurements {
            heading: Some(-179f64.to_radians()),
            ..Default::default()
        });
        assert!(out.used.heading);
        let psi = ekf.state().eta[3];
        // Moved towards ±180° across the branch cut, not 358° the other way.
        assert!(psi.abs() > 179f64.to_radians(), "ψ = {}°", psi.to_degrees());
        assert!(out.nis[2].unwrap() < 0.01);
    }

    #[test]
    fn only_present_channels_are_used_and_covariance_shrinks_there() {
        let mut ekf = filter();
        let before = ekf.std_dev();
        let out = ekf.update(&Measurements {
            depth: Some(2.0),
            dvl_uvw: Some([0.1, 0.0, 0.0]),
            ..Default::default()
        });
        assert!(out.used.depth && out.used.dvl);
        assert!(!out.used.usbl && !out.used.heading && !out.used.gyro);
        let after = ekf.std_dev();
        assert!(after[2] < before[2] && after[4] < before[4]);
        assert_eq!(after[0], before[0]);
        // Hand value for the scalar depth update: P⁺ = P R / (P + R) = 1·1/2.
        assert!((after[2].powi(2) - 0.5).abs() < 1e-12);
        assert!((ekf.state().eta[2] - 1.0).abs() < 1e-12);
        let out = ekf.update(&Measurements::default());
        assert!(out.used.is_empty() && out.gated.is_empty());
    }

    #[test]
    fn non_finite_inputs_are_rejected_and_leave_the_filter_unchanged() {
        let mut ekf = filter();
        let x0 = *ekf.state_vector();
        assert!(
            ekf.predict(0.1, &Vector4::new(f64::NAN, 0.0, 0.0, 0.0))
                .is_err()
        );
        assert!(ekf.predict(0.0, &Vector4::zeros()).is_err());
        assert!(ekf.predict(f64::INFINITY, &Vector4::zeros()).is_err());
        let out = ekf.update(&Measurements {
            usbl_xy: Some([f64::NAN, 1.0]),
            gyro_r: Some(f64::INFINITY),
            ..Default::default()
        });
        assert!(out.invalid.usbl && out.invalid.gyro && out.used.is_empty());
        assert_eq!(*ekf.state_vector(), x0);
        assert!(ekf.covariance().cholesky().is_some());
    }

    #[test]
    fn prediction_reaches_the_thrust_drag_balance() {
        // Constant surge force X: steady u solves X = X_u u + X_|u|u u².
        let mut ekf = filter();
        let model = builtin::argus_mini();
        let x_force = 84.375; // = 250·0.25 + 350·0.25²
        for _ in 0..600 {
            ekf.predict(0.1, &Vector4::new(x_force, 0.0, 0.0, 0.0))
                .unwrap();
        }
        let nu = ekf.state().nu;
        let expected = 0.25;
        assert_eq!(model.d_linear[0], 250.0);
        assert!((nu[0] - expected).abs() < 1e-4, "u = {}", nu[0]);
        assert!(ekf.covariance().cholesky().is_some());
    }

    #[test]
    fn bias_is_estimated_from_a_constant_unmodelled_force() {
        // Truth: the vehicle held still by an unknown world-frame force that the
        // thrusters cancel: measured ν = 0 while τ̂ = [20, 0, 0, 0] ⇒ b_x ≈ −20 N.
        let mut params = EkfParams::field();
        params.bias_time_constants_s = Vector4::repeat(1.0e6);
        // The field Q_ν (12 (m/s²)²/Hz) explains almost any force as noise and
        // makes the bias converge over many minutes; use a model-trusting Q_ν.
        for i in 4..8 {
            params.q_diag[i] = 1e-3;
        }
        let mut ekf = Ekf::new(&builtin::argus_mini(), params).unwrap();
        for _ in 0..3000 {
            ekf.predict(0.1, &Vector4::new(20.0, 0.0, 0.0, 0.0))
                .unwrap();
            ekf.update(&Measurements {
                usbl_xy: Some([0.0, 0.0]),
                depth: Some(0.0),
                heading: Some(0.0),
                dvl_uvw: Some([0.0, 0.0, 0.0]),
                gyro_r: Some(0.0),
            });
        }
        let b = ekf.state().bias;
        assert!((b[0] + 20.0).abs() < 1.0, "b = {b}");
        // g: B − W = −0.91 N pulls down; the vertical bias holds it up.
        assert!((b[2] - (model_restoring_z())).abs() < 0.2, "b_z = {}", b[2]);
    }

    fn model_restoring_z() -> f64 {
        builtin::argus_mini().restoring()[2]
    }

    #[test]
    fn field_tuning_is_the_papers() {
        let p = EkfParams::default();
        assert_eq!(p, EkfParams::field());
        assert_eq!(p.bias_time_constants_s, Vector4::repeat(100.0));
        assert_eq!(
            p.e_diag.as_slice(),
            &[1.0, 1.0, 1.0, 1.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0]
        );
        assert_eq!(
            p.q_diag.as_slice(),
            &[0.5, 0.5, 2.0, 2.0, 3.0, 3.0, 1.0, 2.0, 1.0, 1.0, 1.0, 1.0]
        );
        assert_eq!(
            p.r_diag.as_slice(),
            &[3.0, 3.0, 1.0, 1.0, 1.0, 1.0, 5.0, 2.0]
        );
        assert_eq!(
            p.initial_std.as_slice(),
            &[
                5.0, 5.0, 1.0, 0.5, 0.5, 0.5, 0.5, 0.2, 20.0, 20.0, 20.0, 5.0
            ]
        );
        assert_eq!(p.max_step_s, 0.1);
        let g = GateParams::default();
        assert_eq!(
            (
                g.usbl,
                g.depth,
                g.heading,
                g.dvl,
                g.gyro,
                g.max_consecutive_rejections
            ),
            (13.82, 10.83, 10.83, 16.27, 10.83, 3)
        );
        let c = g.usbl_consensus;
        assert_eq!(
            (c.window, c.min_agreeing, c.tolerance_m, c.drift_m_per_s),
            (4, 3, 2.0, 0.05)
        );
        // G = E Q Eᵀ
        assert_eq!(p.process_noise_density()[4], 12.0);
        let h = HistoryParams::default();
        assert_eq!(p.history, h);
        assert_eq!(
            (h.max_latency_s, h.max_steps, h.measurements_per_step),
            (2.0, 64, 4)
        );
        assert!(!HistoryParams::disabled().enabled());
    }

    /// A small deterministic generator for the tests (xorshift64*).
    struct TestRng(u64);

    impl TestRng {
        fn uniform(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
        }

        fn normal(&mut self) -> f64 {
            let (a, b) = (self.uniform().max(1e-300), self.uniform());
            math::sqrt(-2.0 * a.ln()) * (core::f64::consts::TAU * b).cos()
        }
    }

    /// A vehicle at rest at `truth` (m) without a DVL, as after the DVL loss of
    /// `worlds/fault-dvl-usbl.toml`: depth, compass and gyro at 10 Hz, a USBL fix
    /// every 3 s with 0.5 m noise; `fix(k)` may replace fix `k` (returns the fix
    /// to deliver, `None` for none). Returns the largest horizontal error after
    /// `from_fix` and the errors just after each fix.
    fn run_fixes(
        ekf: &mut Ekf,
        rng: &mut TestRng,
        truth: [f64; 2],
        fixes: usize,
        mut fix: impl FnMut(usize, [f64; 2], &mut TestRng) -> Option<[f64; 2]>,
    ) -> Vec<f64> {
        let mut errors = Vec::new();
        for k in 0..fixes {
            for _ in 0..30 {
                ekf.predict(0.1, &Vector4::zeros()).unwrap();
                ekf.update(&Measurements {
                    depth: Some(0.0),
                    heading: Some(0.0),
                    gyro_r: Some(0.0),
                    ..Default::default()
                });
            }
            let z = [truth[0] + 0.5 * rng.normal(), truth[1] + 0.5 * rng.normal()];
            if let Some(z) = fix(k, z, rng) {
                ekf.update(&Measurements {
                    usbl_xy: Some(z),
                    ..Default::default()
                });
            }
            let e = ekf.state().eta;
            errors.push(math::sqrt(
                (e[0] - truth[0]).powi(2) + (e[1] - truth[1]).powi(2),
            ));
        }
        errors
    }

    fn max_of(v: &[f64]) -> f64 {
        v.iter().copied().fold(0.0, f64::max)
    }

    #[test]
    fn a_burst_of_random_outliers_does_not_capture_the_estimate() {
        // 200 bursts of 10 consecutive fixes, each 5 m off in a random direction
        // (the fault-dvl-usbl burst: 30 s of fixes every 3 s), after 20 good fixes.
        let mut worst: f64 = 0.0;
        let mut captured = 0;
        for seed in 1..=200u64 {
            let mut rng = TestRng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
            let mut ekf = filter();
            let errors = run_fixes(&mut ekf, &mut rng, [3.0, -2.0], 40, |k, z, rng| {
                if (20..30).contains(&k) {
                    let dir = core::f64::consts::TAU * rng.uniform();
                    Some([z[0] + 5.0 * dir.cos(), z[1] + 5.0 * dir.sin()])
                } else {
                    Some(z)
                }
            });
            let burst = max_of(&errors[20..]);
            worst = worst.max(burst);
            if burst > 2.0 {
                captured += 1;
            }
        }
        // Without the consensus test the first outlier is fused (NIS ≤ 25/3 < 13.82)
        // and the error jumps to about 4 m in every burst.
        std::println!("{captured} of 200 bursts moved the estimate > 2 m, worst {worst:.2} m");
        // Measured: 7 of 200 bursts get in (four mutually agreeing outliers in a
        // row), worst error 5.51 m: never more than the outlier's size plus the
        // ~0.6 m error of the fused fixes.
        assert!(
            captured <= 10,
            "{captured} of 200 bursts moved the estimate > 2 m (worst {worst:.2} m)"
        );
        assert!(worst < 5.0 + 1.0, "worst error in a burst {worst:.2} m");
    }

    #[test]
    fn a_single_outlier_is_never_fused() {
        for seed in 1..=50u64 {
            let mut rng = TestRng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
            let mut ekf = filter();
            let errors = run_fixes(&mut ekf, &mut rng, [0.0, 0.0], 15, |k, z, _| {
                if k == 10 {
                    Some([z[0] + 4.0, z[1] - 3.0])
                } else {
                    Some(z)
                }
            });
            assert!(
                errors[10] < 1.5,
                "seed {seed}: error {:.2} m after the outlier",
                errors[10]
            );
        }
    }

    #[test]
    fn a_genuine_jump_and_a_long_outage_are_reacquired_from_the_fourth_fix() {
        for seed in 1..=50u64 {
            // A jump: the filter believes (0, 0) after 10 fixes there; the vehicle
            // is then found 8 m away (e.g. a wrong initial fix or a tow).
            let mut rng = TestRng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
            let mut ekf = filter();
            run_fixes(&mut ekf, &mut rng, [0.0, 0.0], 10, |_, z, _| Some(z));
            let errors = run_fixes(&mut ekf, &mut rng, [8.0, 0.0], 6, |_, z, _| Some(z));
            // The first three new fixes are held (they disagree with the old
            // ones), the fourth agrees with them and is fused (the fifth when
            // noise puts two of the first four more than 2 m apart: seed 19).
            assert!(errors[2] > 7.0, "seed {seed}: {errors:?}");
            assert!(max_of(&errors[4..]) < 1.5, "seed {seed}: {errors:?}");
            // A long outage (40 fixes = 120 s without a fix) after which the
            // vehicle is found 12 m from where the filter believes it.
            let mut ekf = filter();
            run_fixes(&mut ekf, &mut rng, [0.0, 0.0], 10, |_, z, _| Some(z));
            run_fixes(&mut ekf, &mut rng, [0.0, 0.0], 40, |_, _, _| None);
            let errors = run_fixes(&mut ekf, &mut rng, [0.0, 12.0], 6, |_, z, _| Some(z));
            // Fused from the fourth fix, or the fifth when noise puts two of
            // the first four more than 2 m apart (seed 15).
            assert!(max_of(&errors[4..]) < 2.0, "seed {seed}: {errors:?}");
        }
    }

    /// The field tuning learns an unmodelled force slowly: the vehicle held at
    /// rest by 156 N of thrust against a current (the drag of 0.4 m/s through
    /// the water, `worlds/fault-current-step.toml`), the DVL (5 Hz) and the
    /// USBL (every 4 s) both saying "at rest", for 300 s. The filter's surge
    /// estimate then leads the truth by about 0.11 m/s (mean over the last
    /// 150 s) and its bias holds about 11 of the 156 N: the Sec. 6.2 `Q_ν`
    /// (12 (m/s²)²/Hz) explains the force as velocity noise and `R_dvl`
    /// (1 (m/s)²) weights the DVL little. This is why the GSTA, tracking the
    /// estimate, stalls in that world. A characterisation of the paper's
    /// tuning, not a target.
    #[test]
    fn field_tuning_surge_estimate_leads_under_an_unmodelled_force() {
        let mean_u_hat = |tau_x: f64| {
            let mut ekf = filter();
            let (mut sum, mut n) = (0.0, 0.0);
            for k in 0..3000 {
                ekf.predict(0.1, &Vector4::new(tau_x, 0.0, 0.0, 0.0))
                    .unwrap();
                let mut m = Measurements {
                    depth: Some(0.0),
                    heading: Some(0.0),
                    gyro_r: Some(0.0),
                    ..Default::default()
                };
                if k % 2 == 0 {
                    m.dvl_uvw = Some([0.0; 3]);
                }
                if k % 40 == 0 {
                    m.usbl_xy = Some([0.0, 0.0]);
                }
                ekf.update(&m);
                if k >= 1500 {
                    sum += ekf.state().nu[0];
                    n += 1.0;
                }
            }
            (sum / n, ekf.state().bias[0])
        };
        assert_eq!(mean_u_hat(0.0).0, 0.0);
        let (u_hat, b_x) = mean_u_hat(156.0);
        assert!((0.09..0.14).contains(&u_hat), "mean u_hat {u_hat}");
        assert!((-20.0..-5.0).contains(&b_x), "b_x {b_x}");
    }

    fn all_channels(k: usize) -> Measurements {
        let x = k as f64;
        Measurements {
            usbl_xy: None,
            depth: Some(0.01 * x),
            heading: Some(0.002 * x),
            dvl_uvw: Some([0.1 + 0.001 * x, 0.0, -0.002]),
            gyro_r: Some(0.001),
        }
    }

    fn usbl(x: f64) -> Measurements {
        Measurements {
            usbl_xy: Some([x, -0.5 * x]),
            ..Default::default()
        }
    }

    fn assert_same(a: &Ekf, b: &Ekf) {
        assert_eq!(a.state_vector(), b.state_vector());
        assert_eq!(a.covariance(), b.covariance());
        assert_eq!(a.time_s(), b.time_s());
    }

    #[test]
    fn a_late_fix_gives_the_filter_that_had_it_on_time() {
        let tau = Vector4::new(60.0, 5.0, 2.0, 1.0);
        // On time: the fix at step 3 (t = 0.3 s), after that step's other channels.
        let mut on_time = filter();
        for k in 0..15 {
            if k > 0 {
                on_time.predict(0.1, &tau).unwrap();
            }
            on_time.update(&all_channels(k));
            if k == 3 {
                on_time.update(&usbl(1.5));
            }
        }
        // Late: the same fix arrives at step 13 (1.0 s later), stamped 0.3 s.
        let mut late = filter();
        for k in 0..15 {
            if k > 0 {
                late.predict(0.1, &tau).unwrap();
            }
            late.update(&all_channels(k));
            if k == 13 {
                let t = late.history[3].t0_s; // 0.1 + 0.1 + 0.1 on the filter's clock
                let out = late.update_at(t, &usbl(1.5));
                assert!(out.late.usbl && out.used.usbl && out.too_old.is_empty());
            }
        }
        assert_same(&on_time, &late);
        // As if current, it would be different.
        let mut wrong = filter();
        for k in 0..15 {
            if k > 0 {
                wrong.predict(0.1, &tau).unwrap();
            }
            wrong.update(&all_channels(k));
            if k == 13 {
                wrong.update(&usbl(1.5));
            }
        }
        assert!((wrong.state_vector() - on_time.state_vector()).norm() > 1e-3);
    }

    #[test]
    fn a_fix_inside_a_step_splits_the_prediction_there() {
        let tau = Vector4::new(60.0, 5.0, 2.0, 1.0);
        // Reference: predictions of 0.1, 0.1, then 0.03 + the fix + 0.07, ...
        let mut split = filter();
        split.predict(0.1, &tau).unwrap();
        split.predict(0.1, &tau).unwrap();
        split.predict(0.03, &tau).unwrap();
        split.update(&usbl(0.8));
        split.predict(0.07, &tau).unwrap();
        for _ in 0..5 {
            split.predict(0.1, &tau).unwrap();
        }
        let mut late = filter();
        for _ in 0..8 {
            late.predict(0.1, &tau).unwrap();
        }
        let t = late.history[2].t0_s + 0.03;
        let out = late.update_at(t, &usbl(0.8));
        assert!(out.late.usbl && out.used.usbl);
        // The same operations on the same numbers, but the clock of `split`
        // added 0.03 + 0.07, so allow for rounding in the step lengths.
        let p_scale = split.covariance().amax();
        assert!((split.state_vector() - late.state_vector()).amax() < 1e-12);
        assert!((split.covariance() - late.covariance()).amax() < 1e-12 * p_scale);
    }

    #[test]
    fn too_old_invalid_and_future_times_and_a_bounded_history() {
        let tau = Vector4::new(30.0, 0.0, 0.0, 0.0);
        let mut ekf = filter();
        let cap = ekf.history.capacity();
        for k in 0..500 {
            ekf.predict(0.1, &tau).unwrap();
            ekf.update(&all_channels(k));
            assert!(ekf.history.len() <= ekf.params.history.max_steps + 1);
        }
        // 2 s of history at 10 Hz: the 20 closed steps of [48, 50) s, the one
        // ending at 48 s (kept while a fix at exactly 48 s is accepted) and
        // the open one; the buffer never grew.
        assert_eq!(ekf.history.len(), 22);
        assert_eq!(ekf.history.capacity(), cap);
        assert!((ekf.time_s() - 50.0).abs() < 1e-9);
        assert!((ekf.oldest_fusable_time_s() - 48.0).abs() < 1e-9);
        let before = (*ekf.state_vector(), *ekf.covariance());
        let out = ekf.update_at(47.5, &usbl(3.0));
        assert!(out.too_old.usbl && out.used.is_empty());
        let out = ekf.update_at(f64::NAN, &usbl(3.0));
        assert!(out.invalid.usbl && out.used.is_empty());
        assert_eq!((*ekf.state_vector(), *ekf.covariance()), before);
        // A time ahead of the filter's clock: fused now.
        let mut now = ekf.clone();
        let a = ekf.update_at(ekf.time_s() + 0.05, &usbl(3.0));
        let b = now.update(&usbl(3.0));
        assert!(a.used.usbl && a.late.is_empty());
        assert_eq!(a, b);
        assert_same(&ekf, &now);
        // Without a history a late fix is dropped.
        let mut p = EkfParams::field();
        p.history = HistoryParams::disabled();
        let mut off = Ekf::new(&builtin::argus_mini(), p).unwrap();
        off.predict(0.1, &tau).unwrap();
        assert!(off.update_at(0.05, &usbl(1.0)).too_old.usbl);
        assert!(off.history.is_empty());
        // Bad history parameters.
        p.history = HistoryParams {
            max_latency_s: 1.0,
            max_steps: 0,
            measurements_per_step: 4,
        };
        assert!(Ekf::new(&builtin::argus_mini(), p).is_err());
        p.history.max_latency_s = f64::NAN;
        assert!(Ekf::new(&builtin::argus_mini(), p).is_err());
    }
}
