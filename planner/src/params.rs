//! Parameters of the elastic band (paper Sec. 3, 5.1.1, 5.2.1, 6.2) and their presets.
//!
//! | field | symbol | unit | `simulation()` Sec. 5.1.1 | `lab()` Table 1a | `field()` Table 2 |
//! |---|---|---|---|---|---|
//! | `k_int` | k_int, Eq. (9)–(10) | force / m | 10 | 0.5 | 4 |
//! | `k_ext` | k_ext, Eq. (11)–(13) | force | 10 | 2.5 | 4 |
//! | `k_surface` | k_surface, Eq. (14)–(15) | force | 0.3 | 2.5 | 0.3 |
//! | `k_seafloor` | k_seafloor, Eq. (16)–(17) | force | 0 | 0 | 0 |
//! | `k_net` | k_net, Eq. (31) | force | 20 | 0 (not used) | 4 (assumed) |
//! | `r_min` | r_min | m | 0.9 | 0.3 | 1 |
//! | `r_max` | r_max | m | 5 | 0.4 | 3 |
//! | `d_safe` | d_safe | m | 0.3 | 0.05 | 1.5 |
//! | `d_ol` | d_ol | m | 0.65 | 0.1 | 1.5 |
//! | `acceptance_radius` | — | m | 1 (assumed) | 0.3 (assumed) | 1 (Sec. 6.2.1) |
//! | `repulsion` | | | `Clearance` (Eq. 12) | `RMax` (Eq. 33) | `Clearance` |
//! | `deformation` | | | `Free` | `VerticalOnly` (Sec. 5.2.1) | `Free` |
//!
//! "force" is the paper's artificial force unit: the potentials are dimensionless energies,
//! so a force is energy per metre. Values the paper does not state are marked "assumed" and
//! explained on the preset.

use thiserror::Error;

use crate::guidance::{GuidanceParams, SpeedLaw};

/// Which exponent `D_aff` the obstacle potential (11) uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Repulsion {
    /// Eq. (12): `D_aff = d − r_min − d_safe`, with `d` the exact signed distance from the
    /// bubble centre to the obstacle surface (`‖p_b − p_o‖ − r_o` for a ball).
    #[default]
    Clearance,
    /// Eq. (33), the lab trials: `D_aff = ‖p_b − p_o‖ − r_max`, the distance to the ball's
    /// *centre*. A shape other than a ball has no centre; there `D_aff = d − r_max` with `d`
    /// the distance to its surface.
    RMax,
}

/// Which directions the relaxation may move bubbles in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Deformation {
    /// Full 3D gradient descent (Sec. 3.4).
    #[default]
    Free,
    /// The lab trials (Sec. 5.2.1): the gradient `∇` of (10) and (13) is replaced by
    /// `∂/∂z`, so bubbles only move vertically; applied to every force term here (each term
    /// keeps its z component, weighted by length share under
    /// [`Discretization::LengthWeighted`], whose along-band projection is not applied: it is
    /// no gradient of the paper's potentials).
    VerticalOnly,
}

/// How the per-bubble forces relate to the band's discretisation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Discretization {
    /// Eq. (10) and (18) as printed: springs of stiffness `k_int` and natural length
    /// `r_min`, and every bubble gets the full external forces.
    Paper,
    /// A discretisation-independent band (the default):
    /// * the external forces (obstacles, nets, surface, seafloor) on interior bubble `i` are
    ///   weighted by its share of band length, `w_i = min(1, s̄_i / s_ref)`, with `s̄_i` the
    ///   mean of its two spacings and `s_ref = 2 r_max − d_ol` (the largest free-space
    ///   spacing, where the paper's per-bubble force is recovered), and their component along
    ///   the band (`p_{i+1} − p_{i−1}`) is removed, as in Quinlan's elastic bands (a bubble
    ///   inside a solid keeps its full force, so that a band can leave an obstacle);
    /// * each spring is a Hooke spring (Eq. 10's form) whose natural length and stiffness
    ///   follow the radii of its two bubbles, so that every gap sits at the same fraction of
    ///   the spacing interval Eq. (20)–(22) allow (see `Band` docs, "springs").
    ///
    /// Why: with the printed forces the equilibrium depends on the number of bubbles, and
    /// insertion/removal never settle. Near an obstacle Eq. (19) gives `r_min` and Eq. (22)
    /// then needs spacings `≤ 2 r_min − d_ol` (0.5 m with Table 2, *below* the natural length
    /// `r_min` = 1 m, so the springs push and the chain buckles). A dense chain has weak
    /// springs but as many full repulsions as bubbles, so it balloons away, its bubbles grow
    /// to `r_max` and are removed (Eq. 20–21), the sparse band is pulled back, becomes dense
    /// again, and so on: a limit cycle, observed on the field case 6.2.2 (loops 5 m wide). With
    /// a common tension `T` and force per length, the transverse balance `T κ = q / s_ref` no
    /// longer depends on the spacing. Bubbles next to a large one would also be covered by it
    /// (Eq. 20) at any uniform spacing; the radius-aware springs keep them just outside.
    #[default]
    LengthWeighted,
}

/// How one gradient-descent iteration (Algorithm 1 lines 10–14) moves the free bubbles.
///
/// The paper names gradient descent (Sec. 3.4, citing Lemaréchal 2012 and Lee and Tsai 2011)
/// and says it was run "iteratively through each bubble" (Sec. 7); it gives no step size.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum StepRule {
    /// All free bubbles at once (Jacobi-like), one damped Newton step for the spring chain:
    /// `Δp = γ H⁻¹ f` per run of free bubbles, `H` the chain's tridiagonal stiffness plus the
    /// exponential forces' curvature (see `Band`). The default.
    #[default]
    Chain,
    /// Bubble after bubble (Gauss–Seidel), each from its neighbours' *updated* positions, by
    /// the bubble's own Newton step `Δp_i = γ f_i / (k_{i−1} + k_i + c_i)` (`c_i` the
    /// curvature of its exponential forces): Algorithm 1 line 14, `p_i ← argmin ‖f_sum^i‖`
    /// with the neighbours held, applied "iteratively through each bubble" (Sec. 7).
    PerBubble,
}

/// How the band treats obstacle velocities ([`Obstacle::velocity`](crate::Obstacle)).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ObstacleMotion {
    /// The paper's band (Sec. 3): every obstacle is where it is now; velocities are ignored.
    #[default]
    Static,
    /// The velocity-aware (space-time) band: each bubble gets an expected arrival time, and
    /// the distance of Eqs. (11)–(13) and (19) is to the obstacle's swept volume over the
    /// bubble's arrival-time window (see [`Prediction`] and the `band` module docs).
    Predict(Prediction),
}

/// Arrival-time model of [`ObstacleMotion::Predict`].
///
/// The band does not run the guidance law, so it carries the part of it that sets the speed:
/// the speed law and `U_min`, `U_max` of [`GuidanceParams`] (Eq. 26 or Eq. 32). Bubble `0` is
/// reached at `t = 0`; the segment from bubble `j` to bubble `j + 1` (length `L_j`) is
/// travelled at
/// * Eq. (26) ([`SpeedLaw::BubbleRadius`]):
///   `U_j = (r_j − r_min)(U_max − U_min)/(r_max − r_min) + U_min`, the speed the guidance law
///   commands when bubble `j` is the vehicle's bubble (its radius as last computed, Eq. 19);
/// * Eq. (32) ([`SpeedLaw::TimeConstant`]): `U_j = clamp(L_j / t_c, U_min, U_max)`, the speed
///   commanded when bubble `j + 1` is the next bubble and the vehicle is at bubble `j`.
///
/// Bubble `i` is reached at `t_i = Σ_{j<i} L_j / U_j`, and its window is from the middle of
/// the segment before it to the middle of the segment after it:
/// `[t_i − ½ L_{i−1}/U_{i−1}, t_i + ½ L_i/U_i]`, widened by `time_margin` (the lower end
/// multiplied by `1 − time_margin`, the upper by `1 + time_margin`) and clipped to
/// `[0, horizon_s]`. These are estimates: the vehicle lags its reference, currents push it,
/// and the radii change as the band moves; `time_margin` covers the error.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct Prediction {
    /// The guidance law's speed law (Eq. 26 or Eq. 32).
    pub speed_law: SpeedLaw,
    /// `U_min` of the guidance law \[m/s\], > 0.
    pub u_min: f64,
    /// `U_max` of the guidance law \[m/s\], ≥ `u_min`.
    pub u_max: f64,
    /// Predictions stop at this time \[s\], > 0: later windows are clipped to it (a constant
    /// velocity is not believed for ever: an obstacle on a looping path turns). Default 30 s
    /// (15 m of band at the simulation preset's `U_max`).
    pub horizon_s: f64,
    /// Relative widening of every arrival-time window (dimensionless, in `[0, 1)`).
    /// Default 0.25.
    pub time_margin: f64,
}

impl Prediction {
    /// The arrival-time model of the guidance parameters `g` (its speed law, `U_min`,
    /// `U_max`), with a 30 s horizon and a 25 % time margin.
    pub fn from_guidance(g: &GuidanceParams) -> Self {
        Self {
            speed_law: g.speed_law,
            u_min: g.u_min,
            u_max: g.u_max,
            horizon_s: 30.0,
            time_margin: 0.25,
        }
    }

    /// Checks finiteness and ranges (`0 < u_min ≤ u_max`, `t_c > 0`, `horizon_s > 0`,
    /// `0 ≤ time_margin < 1`).
    pub fn validate(&self) -> Result<(), ParamsError> {
        GuidanceParams {
            speed_law: self.speed_law,
            u_min: self.u_min,
            u_max: self.u_max,
        }
        .validate()?;
        for (field, value) in [
            ("horizon_s", self.horizon_s),
            ("time_margin", self.time_margin),
        ] {
            if !value.is_finite() {
                return Err(ParamsError::NotFinite { field, value });
            }
            if value < 0.0 {
                return Err(ParamsError::Negative { field, value });
            }
        }
        if self.horizon_s <= 0.0 {
            return Err(ParamsError::NotPositive {
                field: "horizon_s",
                value: self.horizon_s,
            });
        }
        if self.time_margin >= 1.0 {
            return Err(ParamsError::Inconsistent("time_margin must be in [0, 1)"));
        }
        Ok(())
    }

    /// Speed \[m/s\] on a segment of length `length` \[m\] starting at a bubble of radius
    /// `radius` \[m\] (see the type docs).
    pub fn segment_speed(&self, radius: f64, length: f64, band: &BandParams) -> f64 {
        let g = GuidanceParams {
            speed_law: self.speed_law,
            u_min: self.u_min,
            u_max: self.u_max,
        };
        match self.speed_law {
            SpeedLaw::BubbleRadius => crate::guidance::speed_from_radius(radius, &g, band),
            SpeedLaw::TimeConstant { t_c } => {
                crate::guidance::speed_from_time_constant(length, t_c, &g)
            }
        }
    }
}

/// Elastic-band parameters. See the [module docs](self) for the presets table.
///
/// Build from a preset and override fields: `BandParams { d_safe: 2.0, ..BandParams::field() }`.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct BandParams {
    /// Spring stiffness `k_int` of the internal potential, Eq. (9)–(10) \[force/m\]. Must be > 0.
    /// Default (field, Table 2): 4.
    pub k_int: f64,
    /// Obstacle gain `k_ext` of Eq. (11)–(13) \[force\]. ≥ 0. Default: 4.
    pub k_ext: f64,
    /// Sea-surface gain `k_surface` of Eq. (14)–(15) \[force\]. ≥ 0. Default: 0.3.
    pub k_surface: f64,
    /// Seafloor gain `k_seafloor` of Eq. (16)–(17) \[force\]. ≥ 0. Default: 0.
    pub k_seafloor: f64,
    /// Net gain `k_net` of Eq. (31) \[force\]. ≥ 0. Default: 4 (Table 2 lists none; assumed
    /// equal to `k_ext`).
    pub k_net: f64,
    /// Minimum bubble radius and spring rest length `r_min` \[m\], Eq. (9), (19). > 0.
    /// Default: 1 m.
    pub r_min: f64,
    /// Maximum bubble radius `r_max` \[m\], Eq. (19). > `r_min`. Default: 3 m.
    pub r_max: f64,
    /// Safety margin `d_safe` \[m\], Eq. (12), (16), (19). ≥ 0. Default: 1.5 m.
    pub d_safe: f64,
    /// Required overlap of consecutive bubbles `d_ol` \[m\], Eq. (21)–(22).
    /// `0 < d_ol < 2 r_min`. Default: 1.5 m.
    pub d_ol: f64,
    /// A waypoint is reached (popped, Algorithm 1 lines 7–8) when the vehicle is within this
    /// distance of it \[m\]. > 0. Default: 1 m (Sec. 6.2.1).
    pub acceptance_radius: f64,
    /// Exponent of the obstacle potential: Eq. (12) or Eq. (33). Default: `Clearance`.
    pub repulsion: Repulsion,
    /// Free 3D deformation or the lab trials' vertical-only one. Default: `Free`.
    pub deformation: Deformation,
    /// Discretisation of the forces. Default: [`Discretization::LengthWeighted`].
    pub discretization: Discretization,
    /// Margin added to `d_ol` in the removal test Eq. (21) \[m\], ≥ 0. Default: 0.125 m
    /// (a quarter of `2 r_min − d_ol`, the spacing of two minimal bubbles).
    ///
    /// Inserting a bubble at the midpoint of a gap that just violates Eq. (22) makes its two
    /// new gaps sum to just above the Eq. (21) threshold: the paper's two rules have no
    /// hysteresis, and any relaxation afterwards removes and re-inserts bubbles every update.
    pub removal_margin: f64,
    /// Gradient-descent gain `γ` (dimensionless, in `(0, 1]`). The step of bubble `i` is
    /// `Δp_i = α_i f_i` with `α_i = γ / (4 k_int + Σ|f_exp|)`, where `Σ|f_exp|` is the sum of
    /// the magnitudes of the exponential forces on the bubble (for an exponential potential
    /// the magnitude equals its curvature along the normal), i.e. a diagonal Newton-like
    /// preconditioner: `4 k_int` bounds the spring-chain stiffness, so `γ ≤ 1` is stable.
    /// Default: 0.9.
    pub step_gain: f64,
    /// How an iteration moves the bubbles: [`StepRule::Chain`] (default) or
    /// [`StepRule::PerBubble`].
    pub step_rule: StepRule,
    /// Cap on one iteration's displacement of a bubble, as a fraction of its radius
    /// (dimensionless, in `(0, 1)`). Since the radius is at most the clearance minus
    /// `d_safe` (Eq. 19), a bubble cannot be flung through an obstacle. Default: 0.25.
    pub max_step_fraction: f64,
    /// Relaxation stops when no bubble moved more than this in an iteration \[m\]. > 0.
    /// Default: 1e-3 m (the band keeps converging over the next updates, warm-started).
    pub tolerance: f64,
    /// Gradient-descent iterations per relaxation pass (Algorithm 1 lines 10–14). ≥ 1.
    /// Default: 100.
    pub max_iterations: usize,
    /// Insertion rounds per update ("go back to 10", Algorithm 1 line 21). Default: 8.
    pub max_insertion_rounds: usize,
    /// Upper bound on the number of bubbles; insertions stop there (status degraded). ≥ 2.
    /// Default: 1000.
    pub max_bubbles: usize,
    /// Waypoints the band holds at once (≥ 1). A longer mission waits in the band's queue
    /// ([`crate::Band::remaining_waypoints`] lists all of it) and each waypoint joins the
    /// band's end, as a straight leg, when one ahead of it is popped. The paper's band
    /// (Algorithm 1 line 3) spans every waypoint; a horizon keeps a survey of thousands of
    /// waypoints within `max_bubbles` and the update's cost bounded, and changes nothing
    /// for a mission of at most this many waypoints. Default: 32.
    pub waypoint_horizon: usize,
    /// Force magnitude `ε` regarded as negligible \[force\]. Obstacles farther than the range
    /// where their force falls below `ε` are skipped (see [`BandParams::influence_range`]).
    /// > 0. Default: 1e-3.
    pub force_epsilon: f64,
    /// Obstacles where they are now (the paper's band, the default) or predicted along
    /// their velocity over each bubble's arrival time ([`ObstacleMotion::Predict`]).
    pub obstacle_motion: ObstacleMotion,
}

impl Default for BandParams {
    /// The field preset, [`BandParams::field`].
    fn default() -> Self {
        Self::field()
    }
}

impl BandParams {
    /// Field trials, Table 2 (Sec. 6.2); acceptance radius 1 m (Sec. 6.2.1). `k_net` is not in
    /// Table 2 and is set to `k_ext` = 4.
    pub fn field() -> Self {
        Self {
            k_int: 4.0,
            k_ext: 4.0,
            k_surface: 0.3,
            k_seafloor: 0.0,
            k_net: 4.0,
            r_min: 1.0,
            r_max: 3.0,
            d_safe: 1.5,
            d_ol: 1.5,
            acceptance_radius: 1.0,
            repulsion: Repulsion::Clearance,
            deformation: Deformation::Free,
            discretization: Discretization::LengthWeighted,
            removal_margin: 0.125,
            step_gain: 0.9,
            step_rule: StepRule::Chain,
            max_step_fraction: 0.25,
            tolerance: 1e-3,
            max_iterations: 100,
            max_insertion_rounds: 8,
            max_bubbles: 1000,
            waypoint_horizon: 32,
            force_epsilon: 1e-3,
            obstacle_motion: ObstacleMotion::Static,
        }
    }

    /// Simulation studies, Sec. 5.1.1. The acceptance radius is not stated there; 1 m (as in
    /// the field trials) is assumed.
    pub fn simulation() -> Self {
        Self {
            k_int: 10.0,
            k_ext: 10.0,
            k_surface: 0.3,
            k_seafloor: 0.0,
            k_net: 20.0,
            r_min: 0.9,
            r_max: 5.0,
            d_safe: 0.3,
            d_ol: 0.65,
            acceptance_radius: 1.0,
            removal_margin: 0.2875,
            ..Self::field()
        }
    }

    /// Laboratory trials, Table 1a (Sec. 5.2.1): Eq. (33) repulsion and vertical-only
    /// deformation. `k_net` is not used there (0). The acceptance radius is not stated;
    /// 0.3 m (= `r_min`, a bubble) is assumed for the 6.45 m wide basin.
    pub fn lab() -> Self {
        Self {
            k_int: 0.5,
            k_ext: 2.5,
            k_surface: 2.5,
            k_seafloor: 0.0,
            k_net: 0.0,
            r_min: 0.3,
            r_max: 0.4,
            d_safe: 0.05,
            d_ol: 0.1,
            acceptance_radius: 0.3,
            repulsion: Repulsion::RMax,
            deformation: Deformation::VerticalOnly,
            removal_margin: 0.125,
            ..Self::field()
        }
    }

    /// These parameters with the band *as printed* (Sec. 3.3–3.5, Algorithm 1), everything
    /// else kept:
    /// * `discretization = Paper`: Eq. (10) springs of rest length `r_min` and the full
    ///   Eq. (18) force on every bubble;
    /// * `step_rule = PerBubble`: Algorithm 1 lines 10–14 visit the bubbles in turn and set
    ///   `p_i ← argmin ‖f_sum^i‖`, "gradient descent iteratively through each bubble" (Sec. 7);
    /// * `max_iterations = 1`: one such pass per update. Lines 4–5 fetch the vehicle and the
    ///   obstacles anew on every pass of the outer loop, so lines 10–14 run once per update,
    ///   and again only after an insertion ("go back to 10", line 21); the band reaches
    ///   equilibrium over time steps ("updated according to the environment at every time
    ///   step", Sec. 3.2), not within one.
    ///
    /// Relaxed to convergence within each update (`max_iterations = 100`), the printed forces
    /// drive the band through the insert/remove cycle described on
    /// [`Discretization::LengthWeighted`] dozens of times per update (`docs/reproduction.md`).
    ///
    /// The printed band sees obstacles where they are now (Sec. 3): `obstacle_motion` becomes
    /// [`ObstacleMotion::Static`] ([`BandParams::with_default_band`] leaves it so).
    #[must_use]
    pub fn as_printed(self) -> Self {
        Self {
            discretization: Discretization::Paper,
            step_rule: StepRule::PerBubble,
            max_iterations: 1,
            obstacle_motion: ObstacleMotion::Static,
            ..self
        }
    }

    /// These parameters with seaband's default band: `discretization`, `step_rule` and
    /// `max_iterations` of [`BandParams::default`], everything else kept.
    #[must_use]
    pub fn with_default_band(self) -> Self {
        let d = Self::default();
        Self {
            discretization: d.discretization,
            step_rule: d.step_rule,
            max_iterations: d.max_iterations,
            ..self
        }
    }

    /// Distance from a bubble centre beyond which an obstacle is skipped \[m\].
    ///
    /// It is the largest of: `r_max + d_safe` (beyond it Eq. (19) gives `r_max`), and for each
    /// exponential force the distance at which it drops below `force_epsilon`:
    /// Eq. (12) `r_min + d_safe + ln(k_ext/ε)`, Eq. (33) `r_max + ln(k_ext/ε)` (plus the ball
    /// radius, added by the caller), Eq. (31) `r_min + ln(k_net/ε)`.
    pub fn influence_range(&self) -> f64 {
        let ln = |k: f64| {
            if k > self.force_epsilon {
                libm::log(k / self.force_epsilon)
            } else {
                0.0
            }
        };
        let ext = match self.repulsion {
            Repulsion::Clearance => self.r_min + self.d_safe + ln(self.k_ext),
            Repulsion::RMax => self.r_max + ln(self.k_ext),
        };
        let net = self.r_min + ln(self.k_net);
        (self.r_max + self.d_safe).max(ext).max(net)
    }

    /// Checks that every value is finite and in range.
    pub fn validate(&self) -> Result<(), ParamsError> {
        let fields: [(&'static str, f64); 15] = [
            ("removal_margin", self.removal_margin),
            ("k_int", self.k_int),
            ("k_ext", self.k_ext),
            ("k_surface", self.k_surface),
            ("k_seafloor", self.k_seafloor),
            ("k_net", self.k_net),
            ("r_min", self.r_min),
            ("r_max", self.r_max),
            ("d_safe", self.d_safe),
            ("d_ol", self.d_ol),
            ("acceptance_radius", self.acceptance_radius),
            ("step_gain", self.step_gain),
            ("max_step_fraction", self.max_step_fraction),
            ("tolerance", self.tolerance),
            ("force_epsilon", self.force_epsilon),
        ];
        for (field, value) in fields {
            if !value.is_finite() {
                return Err(ParamsError::NotFinite { field, value });
            }
            if value < 0.0 {
                return Err(ParamsError::Negative { field, value });
            }
        }
        let positive = [
            ("k_int", self.k_int),
            ("r_min", self.r_min),
            ("d_ol", self.d_ol),
            ("acceptance_radius", self.acceptance_radius),
            ("step_gain", self.step_gain),
            ("max_step_fraction", self.max_step_fraction),
            ("tolerance", self.tolerance),
            ("force_epsilon", self.force_epsilon),
        ];
        for (field, value) in positive {
            if value <= 0.0 {
                return Err(ParamsError::NotPositive { field, value });
            }
        }
        if self.r_max <= self.r_min {
            return Err(ParamsError::Inconsistent(
                "r_max must be greater than r_min (Eq. 19)",
            ));
        }
        if self.d_ol >= 2.0 * self.r_min {
            return Err(ParamsError::Inconsistent(
                "d_ol must be less than 2 r_min, or two minimal bubbles can never overlap by d_ol (Eq. 22)",
            ));
        }
        if self.step_gain > 1.0 {
            return Err(ParamsError::Inconsistent("step_gain must be in (0, 1]"));
        }
        if self.max_step_fraction >= 1.0 {
            return Err(ParamsError::Inconsistent(
                "max_step_fraction must be in (0, 1)",
            ));
        }
        if self.max_iterations == 0 {
            return Err(ParamsError::Inconsistent(
                "max_iterations must be at least 1",
            ));
        }
        if self.max_bubbles < 2 {
            return Err(ParamsError::Inconsistent("max_bubbles must be at least 2"));
        }
        if self.waypoint_horizon < 1 {
            return Err(ParamsError::Inconsistent(
                "waypoint_horizon must be at least 1",
            ));
        }
        if let ObstacleMotion::Predict(p) = &self.obstacle_motion {
            p.validate()?;
        }
        Ok(())
    }
}

/// A parameter value that [`BandParams::validate`] (or `GuidanceParams::validate`) rejects.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ParamsError {
    /// NaN or infinite.
    #[error("parameter `{field}` is not finite ({value})")]
    NotFinite {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// Negative where only values ≥ 0 make sense.
    #[error("parameter `{field}` is negative ({value})")]
    Negative {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// Zero where only values > 0 make sense.
    #[error("parameter `{field}` must be positive ({value})")]
    NotPositive {
        /// Field name.
        field: &'static str,
        /// Offending value.
        value: f64,
    },
    /// Values that are fine alone but not together.
    #[error("inconsistent parameters: {0}")]
    Inconsistent(&'static str),
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_field_table_2() {
        let p = BandParams::default();
        assert_eq!(p, BandParams::field());
        assert_eq!(
            (p.k_int, p.k_ext, p.k_surface, p.k_seafloor),
            (4.0, 4.0, 0.3, 0.0)
        );
        assert_eq!((p.r_min, p.r_max, p.d_safe, p.d_ol), (1.0, 3.0, 1.5, 1.5));
        assert_eq!(p.acceptance_radius, 1.0);
        assert_eq!(p.k_net, 4.0);
        assert_eq!(p.repulsion, Repulsion::Clearance);
        assert_eq!(p.deformation, Deformation::Free);
        assert_eq!(p.discretization, Discretization::LengthWeighted);
        assert_eq!(p.removal_margin, 0.125);
        assert_eq!(p.step_gain, 0.9);
        assert_eq!(p.step_rule, StepRule::Chain);
        assert_eq!(p.max_step_fraction, 0.25);
        assert_eq!(p.tolerance, 1e-3);
        assert_eq!(p.max_iterations, 100);
        assert_eq!(p.max_insertion_rounds, 8);
        assert_eq!(p.max_bubbles, 1000);
        assert_eq!(p.force_epsilon, 1e-3);
        assert!(p.validate().is_ok());
    }

    #[test]
    fn simulation_preset_sec_5_1_1() {
        let p = BandParams::simulation();
        assert_eq!(
            (p.k_int, p.k_ext, p.k_net, p.k_surface, p.k_seafloor),
            (10.0, 10.0, 20.0, 0.3, 0.0)
        );
        assert_eq!((p.r_min, p.r_max, p.d_ol, p.d_safe), (0.9, 5.0, 0.65, 0.3));
        assert!(p.validate().is_ok());
    }

    #[test]
    fn lab_preset_table_1a() {
        let p = BandParams::lab();
        assert_eq!(
            (p.k_int, p.k_ext, p.k_surface, p.k_seafloor),
            (0.5, 2.5, 2.5, 0.0)
        );
        assert_eq!((p.d_safe, p.d_ol, p.r_max, p.r_min), (0.05, 0.1, 0.4, 0.3));
        assert_eq!(p.repulsion, Repulsion::RMax);
        assert_eq!(p.deformation, Deformation::VerticalOnly);
        assert!(p.validate().is_ok());
    }

    #[test]
    fn validate_rejects_bad_values() {
        let bad = BandParams {
            r_max: 0.5,
            ..BandParams::field()
        };
        assert!(matches!(bad.validate(), Err(ParamsError::Inconsistent(_))));
        let bad = BandParams {
            k_ext: f64::NAN,
            ..BandParams::field()
        };
        assert!(matches!(
            bad.validate(),
            Err(ParamsError::NotFinite { field: "k_ext", .. })
        ));
        let bad = BandParams {
            d_safe: -1.0,
            ..BandParams::field()
        };
        assert!(matches!(
            bad.validate(),
            Err(ParamsError::Negative {
                field: "d_safe",
                ..
            })
        ));
        let bad = BandParams {
            d_ol: 2.0,
            ..BandParams::field()
        };
        assert!(bad.validate().is_err());
        let bad = BandParams {
            k_int: 0.0,
            ..BandParams::field()
        };
        assert!(matches!(
            bad.validate(),
            Err(ParamsError::NotPositive { field: "k_int", .. })
        ));
    }

    #[test]
    fn as_printed_and_back_change_only_the_band() {
        let lab = BandParams::lab();
        let printed = lab.clone().as_printed();
        assert_eq!(printed.discretization, Discretization::Paper);
        assert_eq!(printed.step_rule, StepRule::PerBubble);
        assert_eq!(printed.max_iterations, 1);
        assert!(printed.validate().is_ok());
        let back = printed.with_default_band();
        assert_eq!(back, lab);
    }

    #[test]
    fn influence_range_field() {
        let p = BandParams::field();
        // r_min + d_safe + ln(k_ext / ε) = 1 + 1.5 + ln(4000)
        let expected = 2.5 + libm::log(4000.0);
        assert!((p.influence_range() - expected).abs() < 1e-12);
    }
}
