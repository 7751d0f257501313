//! The elastic band (paper Sec. 3) and its update, Algorithm 1.
//!
//! A band is a list of [`Bubble`]s from the vehicle through every remaining waypoint: the
//! discrete multi-waypoint path `h(s, i)` of Eq. (5)–(8). Bubble 0 is always at the vehicle;
//! waypoint bubbles are held fixed; the others are moved by the forces of Eq. (18) (+ Eq. 31
//! for nets) towards equilibrium.
//!
//! # One update ([`Band::update`])
//! 1. **Rebase** (Algorithm 1 lines 6–9): drop the old first bubble; pop every leading waypoint
//!    the vehicle is within `acceptance_radius` of (with the bubbles before it); drop leading
//!    bubbles the vehicle is inside of (`‖p − p_0‖ ≤ r_0`) while the vehicle stays connected
//!    (Eq. 22) to the bubble after; insert a bubble at the vehicle.
//! 2. **Relax** (lines 10–14): gradient descent, bounded by `max_iterations`, stopping when no
//!    bubble would move more than `tolerance`. The step rule is a preconditioned gradient step
//!    `Δp = γ H⁻¹ f` per run of free bubbles between two fixed ones, where `H` is the spring
//!    chain's stiffness matrix (`k_{j−1} + k_j` on the diagonal, `−k` beside it) plus
//!    `diag(c_i)`, `c_i` the sum of the magnitudes of the exponential forces on bubble `i`
//!    (their curvature along their normals). `H` is the exact Hessian of the springs along the
//!    band and bounds the external curvature, so the step is a damped Newton step for the
//!    springs (one `O(n)` tridiagonal solve per iteration) and does not overshoot for `γ ≤ 1`.
//!    Each step is then capped to `max_step_fraction · r_i`: since `r_i ≤ clearance − d_safe`
//!    (Eq. 19), a bubble cannot jump through an obstacle however large its force.
//!    Vertical-only deformation (Sec. 5.2.1) replaces the gradient of every force term by its
//!    `∂/∂z` (its z component) before anything else is done with it. Spring parameters are
//!    frozen during one relaxation pass. With [`StepRule::PerBubble`] an iteration is instead
//!    one Gauss–Seidel sweep: each free bubble in turn, evaluated at its neighbours' updated
//!    positions, moves by `γ f_i / (k_{i−1} + k_i + c_i)` (same cap); the band as printed
//!    ([`BandParams::as_printed`]) does one such sweep per relaxation pass.
//! 3. **Radii** (Eq. 19) from the exact clearance to the nearest obstacle (solid or net) and to
//!    the seafloor, computed in the same pass as the forces.
//! 4. **Remove** redundant bubbles (Eq. 20–21), **insert** at midpoints where the band is
//!    disconnected (Eq. 22), and relax again ("go back to 10"), at most
//!    `max_insertion_rounds` times and up to `max_bubbles` bubbles, except where the
//!    relaxation undid an insertion before (below).
//! 5. **Report**: the exact minimum clearance of the band *polyline* (segment–shape distances,
//!    with a branch-and-bound that only queries segments that could beat the current minimum,
//!    and the seafloor's vertical clearance minimised exactly along every segment), the sea
//!    surface (no bubble but the vehicle's above `z = 0`), and an honest status. If bubbles
//!    were inserted or removed after the last relaxation pass, the final band is evaluated
//!    once more so that [`Band::forces`] describes it.
//!
//! Obstacles farther than [`BandParams::influence_range`] from a bubble are skipped: the BVH is
//! queried with that range.
//!
//! # Moving obstacles ([`ObstacleMotion::Predict`], issue 12)
//! The paper's band ([`ObstacleMotion::Static`], the default) sees every obstacle where it is
//! now. The velocity-aware band gives each bubble an arrival-time window `[t₀, t₁]` from the
//! band's arc length and the speed the guidance law will command (Eq. 26 or 32; see
//! [`Prediction`]), frozen with the springs for one relaxation pass. In Eqs. (11)–(13) and
//! (19) the distance from a bubble to a solid is then its exact distance to the volume the
//! obstacle sweeps over that window at its velocity, grown by the velocity uncertainty
//! ([`Obstacle::query_swept`](crate::Obstacle::query_swept)); the BVH search box grows by the
//! fastest obstacle's reach over the window. Obstacles with zero velocity and uncertainty get
//! the static query, so a static world gives bit-identical bands in both modes.
//!
//! Under [`Discretization::LengthWeighted`] a bubble's external forces are weighted by its
//! share of band length; a bubble closer than `r_min + d_safe` to a *moving* solid's swept
//! volume keeps more of them, linearly up to all of them at `d_safe` (`tight_weight`):
//! with the length share alone the springs held the band inside d_safe while a crossing
//! ball passed over it (31 of 200 random crossings broke d_safe, 0 with this rule;
//! docs/sweeps.md). Static obstacles and the paper's band are not affected.
//!
//! The report is in space-time too: [`UpdateReport::min_clearance`] is the least distance of
//! every band segment to the volume each obstacle sweeps over the segment's window (a lower
//! bound of what a vehicle running along it then would see), and a waypoint is "in an
//! obstacle" when one sweeps over it at its arrival time. `Blocked(Collision)` is judged on
//! the vehicle's bubble and first segment (whose window starts now); the vehicle's bubble is
//! judged where the obstacles are now (`VehicleInObstacle`). A predicted collision further
//! along, or a bubble left closer than `d_safe` to a moving obstacle's swept volume after the
//! relaxation, is reported as [`DegradedReason::PredictedConflict`]. The global fallback and the reseed place bubbles on
//! the present geometry; the next update predicts again.
//!
//! # Insertions the relaxation undoes
//! Algorithm 1 assumes that after an Eq. (22) insertion the new equilibrium ("go back to
//! 10") is connected. Next to a waypoint it need not be: the waypoint is held fixed, and if
//! the forces push the band away from it harder than a spring at the Eq. (22) limit pulls
//! back, the relaxation moves the new bubble away until the gap to the waypoint is as long
//! as before, whatever the number of bubbles. The lab trials show it (`BandParams::lab`,
//! vertical-only, a waypoint 0.29 m from a ball under Eq. 33 repulsion and the surface
//! force): the bubbles below the waypoint stack up, each insertion slides the stack one place
//! down and Eq. (21) removes the surplus at its foot, ~45 insertions and removals and 72
//! iterations per update at a fixed vehicle position, forever; without Eq. (21) the band
//! grows to `max_bubbles` instead.
//!
//! So the insertion step has a hysteresis, Eqs. (20)–(22) and Algorithm 1's lines unchanged:
//! a gap next to a waypoint that an insertion joined is watched through the rest of that
//! update and the next; if a relaxation leaves it disconnected again and no shorter (within
//! `tolerance`) than before the insertion, it is recorded as *unjoinable*, and Eq. (22) does
//! not insert there again while its two bubbles still intersect (`‖Δp‖ < r_a + r_b`: the band
//! is short of the `d_ol` overlap only). A gap that comes apart entirely is joined again;
//! the record is dropped when its waypoint is reached, on a new mission, new parameters or a
//! reseed. The status reports such a gap honestly, [`DegradedReason::Disconnected`], and the
//! polyline clearance is exact as always. Only gaps next to a waypoint are watched (a fixed
//! end is what lets the forces hold a gap open whatever is inserted); a gap between two free
//! bubbles, and the gap at the vehicle's bubble (rebased every update), are always joined.
//! Gaps are named by their waypoint counted from the end of the band and their side, which
//! insertions, removals and rebasing do not change.
//!
//! # Springs and force weighting
//! Under the default [`Discretization::LengthWeighted`] the spring between bubbles `j` and
//! `j+1` has natural length `lo = |r_j − r_{j+1}|` and stiffness
//! `k_int · (2 r_max − d_ol) / (hi − lo)` with `hi = r_j + r_{j+1} − d_ol`: under a common
//! tension every gap sits at the same fraction of its valid interval `[lo, hi]` (not covered,
//! Eq. 20; connected, Eq. 22). External forces are weighted by the bubble's share of band
//! length and lose their tangential part. [`Discretization::Paper`] uses Eq. (10) and (18)
//! as printed. See [`Discretization`] for why.
//!
//! # Nets (Eq. 31)
//! Each net has a *free side*: by default the side the vehicle is on the first time an update
//! sees the net (it can be set with [`Band::set_net_free_side`]). The side is remembered per
//! [`ObstacleId`] while the net is in the set given to [`Band::update`]: a net whose mesh
//! changes keeps its side when it is updated in place ([`ObstacleSet::replace`]), and the
//! entry of a removed net is dropped at the next update. A bubble on the free side is
//! pushed away from the panel with `k_net e^{−(d − r_min)}`; a bubble that crossed the net is
//! pulled back towards the free side with the saturated `k_net e^{−max(−1, −d − r_min)}`. This
//! is the paper's "outside / inside the net" with "outside" read as "on the free side".

use alloc::vec::Vec;

use parry3d_f64::shape::Segment;
use thiserror::Error;

use crate::Vec3;
use crate::forces::{
    d_aff, external_force, is_covered_by, is_disconnected, neighbours_overlap, net_force,
    radius_from_clearance, seafloor_force, spring_force, surface_force,
};
use crate::numerics::{is_finite_vec, to_glam};
use crate::obstacle::{Bounded, NetSide, ObstacleId, ObstacleKind, ObstacleSet};
use crate::params::{
    BandParams, Deformation, Discretization, ObstacleMotion, ParamsError, Prediction, StepRule,
};
use crate::seafloor::Seafloor;

mod reseed;

/// A node of the band covered by a sphere: `b_i = [p_i, r_i]` (Sec. 3.2).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Bubble {
    /// Centre `p_i^b` \[m, world NED\].
    pub center: Vec3,
    /// Radius `r_i^b` \[m\], Eq. (19).
    pub radius: f64,
    /// `true` for a waypoint bubble (held fixed, popped only when reached).
    pub is_waypoint: bool,
}

/// Per-bubble breakdown of the forces of the last evaluation (for visualisation).
///
/// The terms are the paper's forces at the bubble (before any weighting); `total` is what the
/// relaxation used: their sum under [`Discretization::Paper`], with the external terms
/// weighted by length share and their along-band part removed under
/// [`Discretization::LengthWeighted`]; under [`Deformation::VerticalOnly`] `total` is the
/// `∂/∂z` of each term (its z component), weighted by length share, and nothing else.
/// Fixed bubbles (the vehicle, waypoints) have their forces computed but are not moved.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct BubbleForces {
    /// Springs to the neighbours, Eq. (10).
    pub internal: Vec3,
    /// Sum over solid obstacles, Eq. (13).
    pub obstacle: Vec3,
    /// Sea surface, Eq. (15).
    pub surface: Vec3,
    /// Seafloor, Eq. (17).
    pub seafloor: Vec3,
    /// Sum over nets, Eq. (31).
    pub net: Vec3,
    /// Eq. (18) (+ nets), as applied.
    pub total: Vec3,
}

/// Why an update is degraded (the band is usable but not everything held).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum DegradedReason {
    /// Some consecutive bubbles still violate Eq. (22) after the insertion rounds.
    Disconnected,
    /// Insertions stopped at `max_bubbles`.
    BubbleLimit,
    /// The relaxation hit `max_iterations` before moving less than `tolerance`.
    NotConverged,
    /// A bubble sat exactly on an obstacle surface or at a ball's centre (or two bubbles
    /// coincided with an obstacle), so a fallback force direction was used.
    DegenerateGeometry,
    /// An obstacle returned a non-finite distance at some bubble and was ignored there.
    InvalidObstacle,
    /// [`ObstacleMotion::Predict`] only: after the relaxation, some bubble is closer than
    /// `d_safe` to the swept volume of a *moving* obstacle over the bubble's arrival-time
    /// window, or a segment beyond the first touches a swept volume (a predicted d_safe
    /// violation or collision the band could not resolve).
    PredictedConflict,
}

/// Why an update is blocked (the band is not collision-free).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum BlockedReason {
    /// The vehicle position is not finite; the band was left unchanged.
    InvalidVehicle,
    /// The vehicle is inside a solid obstacle.
    VehicleInObstacle,
    /// A remaining waypoint (index into `remaining_waypoints`) is inside a solid obstacle.
    WaypointInObstacle {
        /// Index into [`Band::remaining_waypoints`].
        index: usize,
    },
    /// The band polyline touches or intersects an obstacle or goes below the seafloor
    /// (checked exactly along every segment).
    Collision,
    /// A bubble other than the vehicle's is above the sea surface (`z < 0`), outside the
    /// configuration space of Eq. (3).
    AboveSurface,
}

/// Outcome of an update.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum BandStatus {
    /// Converged, connected, and the polyline is clear of every obstacle.
    Ok,
    /// Usable, with the reason it is not `Ok`.
    Degraded(DegradedReason),
    /// Not collision-free.
    Blocked(BlockedReason),
}

/// What one [`Band::update`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct UpdateReport {
    /// Ok / degraded / blocked.
    pub status: BandStatus,
    /// Force-evaluation passes over the band (gradient iterations, all rounds).
    pub iterations: usize,
    /// Bubbles in the band after the update.
    pub bubbles: usize,
    /// Bubbles inserted (Eq. 22).
    pub insertions: usize,
    /// Bubbles removed as redundant (Eq. 20–21), not counting reached ones.
    pub removals: usize,
    /// Minimum exact clearance of the band polyline to obstacles and the seafloor \[m\]:
    /// segment–shape distances to obstacles, and the vertical clearance `z_max(x, y) − z`
    /// (as in Eq. 19) minimised exactly along every segment. Negative when a bubble centre is
    /// inside a solid or the polyline goes below the seafloor. `f64::INFINITY` when nothing is
    /// within [`BandParams::influence_range`] of the band and there is no seafloor. Under
    /// [`ObstacleMotion::Predict`] the segments are judged against the obstacles' swept
    /// volumes over their arrival-time windows (module docs, "Moving obstacles").
    pub min_clearance: f64,
    /// Waypoints popped in this update.
    pub waypoints_reached: usize,
}

/// Why a band could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BandError {
    /// Invalid parameters.
    #[error(transparent)]
    Params(#[from] ParamsError),
    /// More waypoints than the band may hold bubbles (`max_bubbles` counts the vehicle's
    /// bubble and every waypoint's).
    #[error("{waypoints} waypoints need more than max_bubbles = {max_bubbles} bubbles")]
    TooManyWaypoints {
        /// Waypoints given.
        waypoints: usize,
        /// `BandParams::max_bubbles`.
        max_bubbles: usize,
    },
    /// The vehicle position or a waypoint is not finite.
    #[error("{what} is not finite")]
    NotFinite {
        /// "vehicle" or "waypoint".
        what: &'static str,
        /// Waypoint index, if a waypoint.
        index: Option<usize>,
    },
}

/// The elastic band. See the [module docs](self).
#[derive(Debug, Clone)]
pub struct Band {
    params: BandParams,
    bubbles: Vec<Bubble>,
    waypoints: Vec<Vec3>,
    forces: Vec<BubbleForces>,
    /// Per-bubble exact clearance to obstacles (solid signed, nets unsigned) \[m\]; ∞ beyond range.
    clearance: Vec<f64>,
    net_sides: Vec<(ObstacleId, NetSide)>,
    // scratch (kept to avoid allocating in steady state)
    steps: Vec<Vec3>,
    curvature: Vec<f64>,
    /// Spring (stiffness, rest length), frozen during one relaxation pass; empty after a
    /// change of topology (see [`Band::spring`]).
    springs: Vec<(f64, f64)>,
    /// `true` when bubbles were inserted or removed since the last evaluation of the whole
    /// band, so `forces` (and the neighbours' springs) do not describe the band yet.
    stale: bool,
    cprime: Vec<f64>,
    dprime: Vec<Vec3>,
    /// Arrival-time windows `[t₀, t₁]` \[s\] per bubble under [`ObstacleMotion::Predict`],
    /// frozen with the springs; empty after a change of topology (see [`Band::window`]).
    windows: Vec<(f64, f64)>,
    /// Gaps next to a waypoint joined by an Eq. (22) insertion in this update or the last,
    /// with their length before the insertion (module docs, "Insertions the relaxation
    /// undoes").
    tried: Vec<GapMemo>,
    /// Gaps next to a waypoint whose insertion the relaxation undid: joined again only once
    /// their bubbles no longer intersect.
    unjoinable: Vec<GapKey>,
}

/// Which side of a waypoint bubble a gap is on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Side {
    /// Between the waypoint and the bubble before it.
    Before,
    /// Between the waypoint and the bubble after it.
    After,
}

/// A gap next to a waypoint bubble, named so that the name survives insertions, removals and
/// rebasing: the waypoint counted from the end of the band (waypoints are only popped from
/// the front) and the side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct GapKey {
    waypoint_from_end: usize,
    side: Side,
}

/// A gap and a length \[m\] recorded for it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct GapMemo {
    key: GapKey,
    length: f64,
    /// Updates that ended since the insertion.
    age: u8,
}

#[derive(Default, Clone, Copy)]
struct Flags {
    not_converged: bool,
    degenerate: bool,
    invalid_obstacle: bool,
    bubble_limit: bool,
    predicted_conflict: bool,
}

struct Eval {
    forces: BubbleForces,
    curvature: f64,
    clearance_obstacles: f64,
    clearance: f64,
}

struct Ctx<'a> {
    params: &'a BandParams,
    range: f64,
    obstacles: &'a ObstacleSet,
    seafloor: &'a Seafloor,
    vehicle: Vec3,
    /// The arrival-time model under [`ObstacleMotion::Predict`]; `None` for the paper's band.
    predict: Option<Prediction>,
    /// Under `predict`: the largest `‖v‖ + σ` of the obstacles \[m/s\], by which a bubble's
    /// search box grows per second of its window.
    reach: f64,
}

impl<'a> Ctx<'a> {
    fn new(
        params: &'a BandParams,
        obstacles: &'a ObstacleSet,
        seafloor: &'a Seafloor,
        vehicle: Vec3,
    ) -> Self {
        let predict = match params.obstacle_motion {
            ObstacleMotion::Static => None,
            ObstacleMotion::Predict(p) => Some(p),
        };
        Ctx {
            params,
            range: params.influence_range(),
            obstacles,
            seafloor,
            vehicle,
            predict,
            reach: if predict.is_some() {
                obstacles.max_speed_bound()
            } else {
                0.0
            },
        }
    }
}

impl Band {
    /// A band from `vehicle` \[m\] through `waypoints` \[m\] (Algorithm 1 line 3): straight
    /// segments, subdivided so that bubbles of radius `r_max` overlap by `d_ol`, with at most
    /// `max_bubbles` bubbles in all (if the legs need more, each gets its share and the first
    /// update reports the band degraded). Radii and shape are computed by the first
    /// [`Band::update`]. The band holds the first `waypoint_horizon` waypoints; the others
    /// join its end as waypoints are popped. Errors: invalid parameters, a non-finite
    /// position, or a horizon of more waypoints than `max_bubbles − 1`.
    pub fn new(params: BandParams, vehicle: Vec3, waypoints: &[Vec3]) -> Result<Band, BandError> {
        params.validate()?;
        let mut band = Band {
            params,
            bubbles: Vec::new(),
            waypoints: Vec::new(),
            forces: Vec::new(),
            clearance: Vec::new(),
            net_sides: Vec::new(),
            steps: Vec::new(),
            curvature: Vec::new(),
            springs: Vec::new(),
            stale: true,
            cprime: Vec::new(),
            dprime: Vec::new(),
            windows: Vec::new(),
            tried: Vec::new(),
            unjoinable: Vec::new(),
        };
        band.set_waypoints(vehicle, waypoints)?;
        Ok(band)
    }

    /// Starts a new mission: replaces the waypoints and rebuilds the band from `vehicle`.
    /// Remembered net sides are kept.
    pub fn set_waypoints(&mut self, vehicle: Vec3, waypoints: &[Vec3]) -> Result<(), BandError> {
        if !is_finite_vec(&vehicle) {
            return Err(BandError::NotFinite {
                what: "vehicle",
                index: None,
            });
        }
        if let Some(i) = waypoints.iter().position(|w| !is_finite_vec(w)) {
            return Err(BandError::NotFinite {
                what: "waypoint",
                index: Some(i),
            });
        }
        let p = &self.params;
        // The band holds the first `waypoint_horizon` waypoints; the rest wait in
        // `self.waypoints` and join the band's end as waypoints are popped (`refill`).
        let all = waypoints;
        let waypoints = &all[..all.len().min(p.waypoint_horizon)];
        if waypoints.len() + 1 > p.max_bubbles {
            return Err(BandError::TooManyWaypoints {
                waypoints: waypoints.len(),
                max_bubbles: p.max_bubbles,
            });
        }
        // Interior bubbles per leg so that bubbles of radius r_max overlap by d_ol, within a
        // budget of max_bubbles for the whole band (vehicle and waypoints included). If the
        // budget is short, every leg gets its share (floor) and the first update reports the
        // band disconnected (Eq. 22) at the bubble limit.
        let spacing = 2.0 * p.r_max - p.d_ol;
        let budget = (p.max_bubbles - 1 - waypoints.len()) as f64;
        let mut last = vehicle;
        let mut wanted_total = 0.0;
        for w in waypoints {
            wanted_total += (libm::ceil((w - last).norm() / spacing) - 1.0).max(0.0);
            last = *w;
        }
        let scale = if wanted_total > budget {
            budget / wanted_total
        } else {
            1.0
        };
        self.bubbles.clear();
        self.bubbles.push(Bubble {
            center: vehicle,
            radius: p.r_max,
            is_waypoint: false,
        });
        let mut last = vehicle;
        for w in waypoints {
            let wanted = (libm::ceil((w - last).norm() / spacing) - 1.0).max(0.0);
            // Not finite only if the leg length overflows; then the leg gets no share.
            let interior = libm::floor(wanted * scale);
            let interior = if interior.is_finite() {
                interior as usize
            } else {
                0
            };
            let n = interior + 1;
            for k in 1..n {
                self.bubbles.push(Bubble {
                    center: last + (w - last) * (k as f64 / n as f64),
                    radius: p.r_max,
                    is_waypoint: false,
                });
            }
            self.bubbles.push(Bubble {
                center: *w,
                radius: p.r_max,
                is_waypoint: true,
            });
            last = *w;
        }
        self.waypoints.clear();
        self.waypoints.extend_from_slice(all);
        self.forces.clear();
        self.forces
            .resize(self.bubbles.len(), BubbleForces::default());
        self.clearance.clear();
        self.clearance.resize(self.bubbles.len(), f64::INFINITY);
        self.springs.clear();
        self.windows.clear();
        self.stale = true;
        self.tried.clear();
        self.unjoinable.clear();
        Ok(())
    }

    /// The parameters.
    pub fn params(&self) -> &BandParams {
        &self.params
    }

    /// Replaces the parameters (validated) without rebuilding the band.
    pub fn set_params(&mut self, params: BandParams) -> Result<(), BandError> {
        params.validate()?;
        self.params = params;
        // Gaps found unjoinable under the old parameters may be joinable under the new ones.
        self.tried.clear();
        self.unjoinable.clear();
        Ok(())
    }

    /// The bubbles, from the vehicle to the last waypoint.
    pub fn bubbles(&self) -> &[Bubble] {
        &self.bubbles
    }

    /// Waypoints not reached yet, in order: the whole rest of the mission, of which the band
    /// holds the first `waypoint_horizon` (bubbles with `is_waypoint`).
    pub fn remaining_waypoints(&self) -> &[Vec3] {
        &self.waypoints
    }

    /// `true` when every waypoint has been reached.
    pub fn is_finished(&self) -> bool {
        self.waypoints.is_empty()
    }

    /// Per-bubble force breakdown of the last update (same order as [`Band::bubbles`]).
    pub fn forces(&self) -> &[BubbleForces] {
        &self.forces
    }

    /// Per-bubble exact clearance to the nearest obstacle of the last update \[m\]
    /// (`f64::INFINITY` beyond the influence range): the distance Eq. (19) used, i.e. under
    /// [`ObstacleMotion::Predict`] to the obstacles' swept volumes over each bubble's
    /// arrival-time window ([`Band::arrival_windows`]).
    pub fn bubble_clearances(&self) -> &[f64] {
        &self.clearance
    }

    /// Per-bubble arrival-time windows `[t₀, t₁]` \[s\] from now, as the last update used them
    /// under [`ObstacleMotion::Predict`] (see [`Prediction`]); empty for the paper's band.
    pub fn arrival_windows(&self) -> &[(f64, f64)] {
        if self.windows.len() == self.bubbles.len() {
            &self.windows
        } else {
            &[]
        }
    }

    /// Sets which side of net `id` is free (overrides the side seen from the vehicle).
    pub fn set_net_free_side(&mut self, id: ObstacleId, side: NetSide) {
        match self.net_sides.iter_mut().find(|(i, _)| *i == id) {
            Some(entry) => entry.1 = side,
            None => self.net_sides.push((id, side)),
        }
    }

    /// The free side recorded for net `id`, if any.
    pub fn net_free_side(&self, id: ObstacleId) -> Option<NetSide> {
        self.net_sides
            .iter()
            .find(|(i, _)| *i == id)
            .map(|(_, s)| *s)
    }

    /// Number of nets whose free side the band remembers: at most the number of nets in the
    /// set of the last update (entries of removed ids are dropped at the start of an update).
    pub fn remembered_net_sides(&self) -> usize {
        self.net_sides.len()
    }

    /// Length of the band polyline \[m\].
    pub fn length(&self) -> f64 {
        self.bubbles
            .windows(2)
            .map(|w| (w[1].center - w[0].center).norm())
            .sum()
    }

    /// One update of Algorithm 1 at vehicle position `vehicle` \[m\]. See the
    /// [module docs](self) for the steps. Never panics; never produces NaN.
    pub fn update(
        &mut self,
        vehicle: Vec3,
        obstacles: &ObstacleSet,
        seafloor: &Seafloor,
    ) -> UpdateReport {
        if !is_finite_vec(&vehicle) {
            return UpdateReport {
                status: BandStatus::Blocked(BlockedReason::InvalidVehicle),
                iterations: 0,
                bubbles: self.bubbles.len(),
                insertions: 0,
                removals: 0,
                min_clearance: f64::INFINITY,
                waypoints_reached: 0,
            };
        }
        let params = self.params.clone();
        let ctx = Ctx::new(&params, obstacles, seafloor, vehicle);
        // The free sides of nets that left the set are forgotten: the memory holds at most one
        // entry per net of `obstacles` (a net that is replaced in place, `ObstacleSet::replace`,
        // keeps its id and its side).
        self.net_sides
            .retain(|(id, _)| obstacles.get(*id).is_some());
        let mut flags = Flags::default();
        let waypoints_reached = self.rebase(vehicle);
        let mut iterations = 0;
        let mut insertions = 0;
        let mut removals = 0;

        for _ in 0..=params.max_insertion_rounds {
            iterations += self.relax(&ctx, &mut flags);
            removals += self.remove_redundant();
            // Insertions next to a waypoint that the relaxation undid (module docs).
            self.note_undone_insertions(params.d_ol, params.tolerance);
            // A vehicle or waypoint inside a solid cannot be joined by Eq. (22) insertions:
            // the gaps next to it stay disconnected whatever is inserted, and relaxation pushes
            // the new bubbles out again, so the band would grow to `max_bubbles` at hundreds of
            // times the cost of an update. No insertions then; the status reports the reason
            // (`VehicleInObstacle` / `WaypointInObstacle`).
            if self.fixed_bubble_in_solid(&ctx) {
                break;
            }
            let inserted = self.insert_disconnected(&ctx, &mut flags);
            insertions += inserted;
            if inserted == 0 {
                break;
            }
        }

        // Insertions or removals after the last relaxation pass (the rounds ran out, or the
        // last round only removed bubbles): evaluate the final band once more, so `forces()`,
        // the clearances and the springs describe the band that is returned.
        if self.stale {
            self.freeze_springs();
            self.evaluate_all(&ctx, &mut flags, true);
        }
        // Insertions joined for a whole update after theirs are forgotten; so are unjoinable
        // gaps whose waypoint is gone.
        self.tried.retain_mut(|t| {
            t.age += 1;
            t.age < 2
        });
        let mut unjoinable = core::mem::take(&mut self.unjoinable);
        unjoinable.retain(|k| self.gap_index(*k).is_some());
        self.unjoinable = unjoinable;

        let (min_clearance, status) = self.judge(&ctx, flags);
        UpdateReport {
            status,
            iterations,
            bubbles: self.bubbles.len(),
            insertions,
            removals,
            min_clearance,
            waypoints_reached,
        }
    }

    /// Algorithm 1 lines 6–9. Returns the number of waypoints popped.
    fn rebase(&mut self, p: Vec3) -> usize {
        let mut reached = 0;
        let old_radius = self.bubbles.first().map_or(self.params.r_max, |b| b.radius);
        // Line 6: the first bubble is the old vehicle position.
        if !self.bubbles.is_empty() {
            self.remove_bubble(0);
        }
        loop {
            // Pop the next waypoint (and the bubbles before it) when within acceptance.
            if let Some(k) = self.bubbles.iter().position(|b| b.is_waypoint)
                && (self.bubbles[k].center - p).norm() <= self.params.acceptance_radius
            {
                for _ in 0..=k {
                    self.remove_bubble(0);
                }
                if !self.waypoints.is_empty() {
                    self.waypoints.remove(0);
                }
                reached += 1;
                self.refill(p);
                continue;
            }
            // Lines 7–8: drop leading bubbles the vehicle is inside of, as long as the vehicle
            // stays connected (Eq. 22, with the vehicle bubble's last radius) to the bubble
            // after it; otherwise the midpoint insertion would put a bubble back there at once.
            let reached = match (self.bubbles.first(), self.bubbles.get(1)) {
                (Some(b), Some(next)) if !b.is_waypoint && (b.center - p).norm() <= b.radius => {
                    !is_disconnected(&p, old_radius, &next.center, next.radius, self.params.d_ol)
                }
                _ => false,
            };
            if !reached {
                break;
            }
            self.remove_bubble(0);
        }
        // Line 9.
        self.insert_bubble(
            0,
            Bubble {
                center: p,
                radius: old_radius,
                is_waypoint: false,
            },
        );
        reached
    }

    /// Brings the band back to `waypoint_horizon` waypoints after a pop: each waiting
    /// waypoint joins the band's end as a straight leg from its last bubble (from
    /// `vehicle` if the band is empty), subdivided as in [`Band::set_waypoints`] within
    /// what is left of `max_bubbles`. The new bubbles get their radius and shape from the
    /// update that follows.
    fn refill(&mut self, vehicle: Vec3) {
        let held = self.bubbles.iter().filter(|b| b.is_waypoint).count();
        let wanted = self.waypoints.len().min(self.params.waypoint_horizon);
        let spacing = 2.0 * self.params.r_max - self.params.d_ol;
        let r_max = self.params.r_max;
        for k in held..wanted {
            if self.bubbles.len() >= self.params.max_bubbles {
                break;
            }
            let w = self.waypoints[k];
            let last = self.bubbles.last().map_or(vehicle, |b| b.center);
            let room = self.params.max_bubbles - self.bubbles.len() - 1;
            let legs = libm::ceil((w - last).norm() / spacing) - 1.0;
            let interior = if legs.is_finite() && legs > 0.0 {
                (legs as usize).min(room)
            } else {
                0
            };
            let n = interior + 1;
            for j in 1..n {
                let at = self.bubbles.len();
                self.insert_bubble(
                    at,
                    Bubble {
                        center: last + (w - last) * (j as f64 / n as f64),
                        radius: r_max,
                        is_waypoint: false,
                    },
                );
            }
            let at = self.bubbles.len();
            self.insert_bubble(
                at,
                Bubble {
                    center: w,
                    radius: r_max,
                    is_waypoint: true,
                },
            );
            // Gap memory is keyed by waypoints counted from the band's end (`gap_key`),
            // which a new waypoint at the end shifts.
            self.tried.clear();
            self.unjoinable.clear();
        }
    }

    /// The band's least vertical clearance to the seafloor \[m\], exactly along every
    /// segment (`z_max − z`: linear along a segment over a flat floor, piecewise quadratic
    /// over a grid), or at the one bubble of a one-bubble band; ∞ without a floor.
    fn seafloor_clearance(&self, ctx: &Ctx<'_>) -> f64 {
        match self.bubbles.as_slice() {
            [only] => ctx
                .seafloor
                .z_max(only.center.x, only.center.y)
                .map_or(f64::INFINITY, |z_max| z_max - only.center.z),
            bubbles => bubbles
                .windows(2)
                .filter_map(|w| {
                    ctx.seafloor
                        .min_clearance_on_segment(&w[0].center, &w[1].center)
                })
                .fold(f64::INFINITY, f64::min),
        }
    }

    fn remove_bubble(&mut self, i: usize) {
        self.bubbles.remove(i);
        self.forces.remove(i);
        self.clearance.remove(i);
        self.springs.clear();
        self.windows.clear();
        self.stale = true;
    }

    fn insert_bubble(&mut self, i: usize, b: Bubble) {
        self.bubbles.insert(i, b);
        self.forces.insert(i, BubbleForces::default());
        self.clearance.insert(i, f64::INFINITY);
        self.springs.clear();
        self.windows.clear();
        self.stale = true;
    }

    fn is_fixed(&self, i: usize) -> bool {
        i == 0 || self.bubbles[i].is_waypoint || i + 1 == self.bubbles.len()
    }

    /// Forces, curvature and clearance of bubble `i` at its current position.
    fn evaluate(&mut self, ctx: &Ctx<'_>, i: usize, flags: &mut Flags) -> Eval {
        let params = ctx.params;
        let p = self.bubbles[i].center;
        let mut f = BubbleForces::default();
        let mut curvature = 0.0;

        // Internal, Eq. (10): bubble 0 and the last bubble have one neighbour.
        if i > 0 && i + 1 < self.bubbles.len() {
            let ((kl, ll), (kr, lr)) = (self.spring(i - 1), self.spring(i));
            f.internal = spring_force(&p, &self.bubbles[i - 1].center, kl, ll)
                + spring_force(&p, &self.bubbles[i + 1].center, kr, lr);
        }
        // Sea surface, Eq. (15).
        f.surface = surface_force(p.z, params.k_surface);
        curvature += f.surface.norm();
        // Seafloor, Eq. (17), and its clearance for Eq. (19).
        let mut clearance = f64::INFINITY;
        if let Some(z_max) = ctx.seafloor.z_max(p.x, p.y) {
            if params.k_seafloor > 0.0 {
                f.seafloor = seafloor_force(p.z, z_max, params);
                curvature += f.seafloor.norm();
            }
            clearance = z_max - p.z;
        }
        // Obstacles within range, Eq. (13) and Eq. (31).
        let mut clear_obs = f64::INFINITY;
        // Under `Predict`: the clearance to the swept volumes of the moving solids only (see
        // `tight_weight`).
        let mut clear_moving = f64::INFINITY;
        // Under `Predict` the bubble's arrival-time window, and a search box grown by how far
        // the fastest obstacle can come in that time.
        let (window, search) = match ctx.predict {
            Some(pred) => {
                let w = self.window(i, &pred);
                (w, ctx.range + ctx.reach * w.1)
            }
            None => ((0.0, 0.0), ctx.range),
        };
        let net_sides = &mut self.net_sides;
        let r = Vec3::repeat(search);
        ctx.obstacles
            .for_each_in_box_with_sigma(&(p - r), &(p + r), |id, o, sigma| {
                // Bounded by the range (issue 13 §4): the same query whenever it matters.
                let q = if ctx.predict.is_some() {
                    o.query_swept_within(&p, window.0, window.1, sigma, ctx.range)
                } else {
                    o.query_within(&p, ctx.range)
                };
                let q = match q {
                    Bounded::Within(q) => q,
                    Bounded::Beyond => return,
                    Bounded::Invalid => {
                        flags.invalid_obstacle = true;
                        return;
                    }
                };
                if q.distance > ctx.range {
                    return;
                }
                flags.degenerate |= q.degenerate;
                clear_obs = clear_obs.min(q.distance);
                match o.kind {
                    ObstacleKind::Solid => {
                        if ctx.predict.is_some() && (o.velocity != Vec3::zeros() || sigma > 0.0) {
                            clear_moving = clear_moving.min(q.distance);
                        }
                        let offset = o.shape.as_ball().map_or(0.0, |b| b.radius);
                        let fe = external_force(
                            d_aff(q.distance, offset, params),
                            &q.normal,
                            params.k_ext,
                        );
                        curvature += fe.norm();
                        f.obstacle += fe;
                    }
                    ObstacleKind::Net => {
                        let side = q.net_side.unwrap_or(NetSide::Outside);
                        let free = match net_sides.iter().find(|(n, _)| *n == id) {
                            Some((_, s)) => *s,
                            None => {
                                // First sight: the vehicle's side is free.
                                let s = o
                                    .query(&ctx.vehicle)
                                    .and_then(|v| v.net_side)
                                    .unwrap_or(side);
                                net_sides.push((id, s));
                                s
                            }
                        };
                        let crossed = side != free;
                        let dir = if crossed { -q.normal } else { q.normal };
                        let fnet = net_force(q.distance, &dir, crossed, params.k_net, params.r_min);
                        curvature += fnet.norm();
                        f.net += fnet;
                    }
                }
            });
        clearance = clearance.min(clear_obs);
        // Vertical-only deformation (Sec. 5.2.1): the gradient ∇ of every potential is
        // replaced by ∂/∂z, i.e. each force term keeps only its z component, before anything
        // else is done with it (the along-band projection below is not a gradient of the
        // paper's potentials, so it is not applied: on a sloped band it would turn horizontal
        // repulsion into a vertical force `F sin a cos a`).
        let vertical = params.deformation == Deformation::VerticalOnly;
        let dz = |v: Vec3| Vec3::new(0.0, 0.0, v.z);
        let mut ext = f.surface + f.seafloor + f.obstacle + f.net;
        let mut internal = f.internal;
        if vertical {
            ext = dz(ext);
            internal = dz(internal);
        }
        // Discretisation (see `Discretization`): per-bubble forces as printed, or weighted
        // by the bubble's share of band length with their tangential part removed.
        if params.discretization == Discretization::LengthWeighted
            && i > 0
            && i + 1 < self.bubbles.len()
        {
            let (prev, next) = (self.bubbles[i - 1].center, self.bubbles[i + 1].center);
            let share = 0.5 * ((next - p).norm() + (p - prev).norm());
            let s_ref = 2.0 * params.r_max - params.d_ol;
            // A bubble inside a solid keeps its full force, so a band can leave an obstacle
            // it was put through.
            let w = if clear_obs < 0.0 {
                1.0
            } else {
                (share / s_ref)
                    .min(1.0)
                    .max(tight_weight(clear_moving, params))
            };
            curvature *= w;
            ext *= w;
            if !vertical && let Some((t, _)) = crate::numerics::safe_normalize(&(next - prev)) {
                ext -= t * t.dot(&ext);
            }
        }
        let mut total = internal + ext;
        if !is_finite_vec(&total) {
            total = Vec3::zeros();
            flags.invalid_obstacle = true;
        }
        f.total = total;
        Eval {
            forces: f,
            curvature: if curvature.is_finite() {
                curvature
            } else {
                0.0
            },
            clearance_obstacles: clear_obs,
            clearance,
        }
    }

    fn apply_eval(&mut self, i: usize, e: &Eval) {
        self.forces[i] = e.forces;
        self.clearance[i] = e.clearance_obstacles;
        self.bubbles[i].radius = radius_from_clearance(e.clearance, &self.params);
    }

    /// Evaluates every bubble (forces, radii). Returns nothing; fills forces/clearance/radius,
    /// and the curvature scratch.
    fn evaluate_all(&mut self, ctx: &Ctx<'_>, flags: &mut Flags, fixed_too: bool) {
        let n = self.bubbles.len();
        self.curvature.resize(n, 0.0);
        for i in 0..n {
            if !fixed_too && self.is_fixed(i) {
                continue;
            }
            let e = self.evaluate(ctx, i, flags);
            self.curvature[i] = e.curvature;
            self.apply_eval(i, &e);
        }
        if fixed_too {
            self.stale = false;
        }
    }

    /// Lines 10–16: relaxation with radii. Returns the number of evaluation passes.
    fn relax(&mut self, ctx: &Ctx<'_>, flags: &mut Flags) -> usize {
        let params = ctx.params;
        let mut passes = 0;
        let mut converged = false;
        self.freeze_springs();
        for it in 0..params.max_iterations {
            let max_step = match params.step_rule {
                StepRule::Chain => {
                    self.evaluate_all(ctx, flags, it == 0);
                    let max_step = self.compute_steps(params);
                    if max_step >= params.tolerance {
                        for (b, s) in self.bubbles.iter_mut().zip(self.steps.iter()) {
                            b.center += s;
                        }
                    }
                    max_step
                }
                StepRule::PerBubble => {
                    if it == 0 {
                        self.evaluate_fixed(ctx, flags);
                    }
                    self.sweep_bubbles(ctx, flags, params)
                }
            };
            passes += 1;
            if max_step < params.tolerance {
                converged = true;
                break;
            }
        }
        if !converged {
            self.evaluate_all(ctx, flags, false);
            passes += 1;
            flags.not_converged = true;
        }
        passes
    }

    /// Evaluates the fixed bubbles (vehicle, waypoints, last) only.
    fn evaluate_fixed(&mut self, ctx: &Ctx<'_>, flags: &mut Flags) {
        let n = self.bubbles.len();
        self.curvature.resize(n, 0.0);
        for i in 0..n {
            if self.is_fixed(i) {
                let e = self.evaluate(ctx, i, flags);
                self.curvature[i] = e.curvature;
                self.apply_eval(i, &e);
            }
        }
    }

    /// [`StepRule::PerBubble`]: one Gauss–Seidel sweep, bubble after bubble, each evaluated
    /// at its neighbours' updated positions and moved by its own capped Newton step
    /// `γ f_i / (k_{i−1} + k_i + c_i)`. Returns the largest step \[m\].
    fn sweep_bubbles(&mut self, ctx: &Ctx<'_>, flags: &mut Flags, params: &BandParams) -> f64 {
        let n = self.bubbles.len();
        self.curvature.resize(n, 0.0);
        let mut max_step: f64 = 0.0;
        for i in 1..n {
            if self.is_fixed(i) {
                continue;
            }
            let e = self.evaluate(ctx, i, flags);
            self.curvature[i] = e.curvature;
            self.apply_eval(i, &e);
            let (kl, kr) = (self.spring(i - 1).0, self.spring(i).0);
            let x = self.forces[i].total * (params.step_gain / (kl + kr + e.curvature));
            let cap = params.max_step_fraction * self.bubbles[i].radius;
            let len = x.norm();
            let step = if len > cap && len > 0.0 {
                x * (cap / len)
            } else {
                x
            };
            if is_finite_vec(&step) {
                self.bubbles[i].center += step;
                max_step = max_step.max(step.norm());
            }
        }
        max_step
    }

    /// Preconditioned, capped gradient step for every free bubble (module docs). Returns the
    /// largest step \[m\].
    fn compute_steps(&mut self, params: &BandParams) -> f64 {
        let n = self.bubbles.len();
        self.steps.clear();
        self.steps.resize(n, Vec3::zeros());
        self.cprime.resize(n, 0.0);
        self.dprime.resize(n, Vec3::zeros());
        let gamma = params.step_gain;
        let mut max_step: f64 = 0.0;
        let mut i = 1;
        while i < n {
            if self.is_fixed(i) {
                i += 1;
                continue;
            }
            // A run of free bubbles [s, e] between fixed ones.
            let s = i;
            let mut e = i;
            while e + 1 < n && !self.is_fixed(e + 1) {
                e += 1;
            }
            // Thomas algorithm for H Δ = γ f, H the spring chain's stiffness matrix
            // (k_{j−1} + k_j on the diagonal, −k on the off-diagonals) + diag(c).
            for j in s..=e {
                let (kl, kr) = (self.spring(j - 1).0, self.spring(j).0);
                let b = kl + kr + self.curvature[j];
                let rhs = self.forces[j].total * gamma;
                if j == s {
                    self.cprime[j] = -kr / b;
                    self.dprime[j] = rhs / b;
                } else {
                    let m = b + kl * self.cprime[j - 1];
                    self.cprime[j] = -kr / m;
                    self.dprime[j] = (rhs + self.dprime[j - 1] * kl) / m;
                }
            }
            let mut next = Vec3::zeros();
            for j in (s..=e).rev() {
                let x = if j == e {
                    self.dprime[j]
                } else {
                    self.dprime[j] - next * self.cprime[j]
                };
                next = x;
                // Cap to a fraction of the radius.
                let cap = params.max_step_fraction * self.bubbles[j].radius;
                let len = x.norm();
                let step = if len > cap && len > 0.0 {
                    x * (cap / len)
                } else {
                    x
                };
                let step = if is_finite_vec(&step) {
                    step
                } else {
                    Vec3::zeros()
                };
                self.steps[j] = step;
                max_step = max_step.max(step.norm());
            }
            i = e + 1;
        }
        max_step
    }

    /// Stiffness \[force/m\] and rest length \[m\] of the spring between bubbles `j` and `j + 1`.
    ///
    /// * [`Discretization::Paper`]: `k_int` and `r_min`, Eq. (10).
    /// * [`Discretization::LengthWeighted`]: the gap has a valid interval `[lo, hi]` with
    ///   `hi = r_j + r_{j+1} − d_ol` (connected, Eq. 22) and `lo = |r_j − r_{j+1}|` (neither
    ///   bubble inside the other, Eq. 20); the spring has rest length `lo` and stiffness
    ///   `k_int · s_ref / (hi − lo)`, `s_ref = 2 r_max − d_ol`. Under a common tension `T` every
    ///   gap then sits at the same fraction `ρ = T/(k_int s_ref)` of its valid interval, so no
    ///   gap is disconnected or covered while `0 < ρ < 1`; in free space (`r = r_max`) this is a
    ///   zero-rest-length spring of stiffness `k_int`.
    ///
    /// The springs frozen by [`Band::freeze_springs`] are used while the band's topology is
    /// the one they were frozen for; after an insertion or removal they are computed from the
    /// current radii (the frozen list is dropped by `insert_bubble` / `remove_bubble`).
    fn spring(&self, j: usize) -> (f64, f64) {
        if self.springs.len() + 1 == self.bubbles.len() {
            self.springs[j]
        } else {
            self.spring_parameters(j)
        }
    }

    /// Computes the springs from the current radii (see [`Band::spring`]).
    fn freeze_springs(&mut self) {
        let n = self.bubbles.len();
        self.springs.clear();
        for j in 0..n.saturating_sub(1) {
            let k = self.spring_parameters(j);
            self.springs.push(k);
        }
        self.windows.clear();
        if let ObstacleMotion::Predict(pred) = self.params.obstacle_motion {
            let mut windows = core::mem::take(&mut self.windows);
            self.arrival_times(&pred, n, &mut windows);
            self.windows = windows;
        }
    }

    /// The arrival-time window of bubble `i` (see [`Prediction`]): the frozen one while the
    /// topology is the one they were frozen for, else computed from the current band.
    fn window(&self, i: usize, pred: &Prediction) -> (f64, f64) {
        if self.windows.len() == self.bubbles.len() {
            self.windows[i]
        } else {
            let mut w = Vec::new();
            self.arrival_times(pred, i + 1, &mut w);
            w[i]
        }
    }

    /// Arrival-time windows of bubbles `0..count` into `out` (see [`Prediction`]).
    fn arrival_times(&self, pred: &Prediction, count: usize, out: &mut Vec<(f64, f64)>) {
        out.clear();
        let n = self.bubbles.len();
        let count = count.min(n);
        let seg_time = |j: usize| -> f64 {
            let (a, b) = (&self.bubbles[j], &self.bubbles[j + 1]);
            let length = (b.center - a.center).norm();
            let speed = pred.segment_speed(a.radius, length, &self.params);
            let t = length / speed;
            if t.is_finite() { t } else { pred.horizon_s }
        };
        let (lo_f, hi_f) = (1.0 - pred.time_margin, 1.0 + pred.time_margin);
        let mut t = 0.0;
        let mut before = 0.0;
        for i in 0..count {
            let after = if i + 1 < n { seg_time(i) } else { 0.0 };
            let lo = (t - 0.5 * before) * lo_f;
            let hi = (t + 0.5 * after) * hi_f;
            out.push((lo.clamp(0.0, pred.horizon_s), hi.clamp(0.0, pred.horizon_s)));
            t += after;
            before = after;
        }
    }

    fn spring_parameters(&self, j: usize) -> (f64, f64) {
        let p = &self.params;
        match p.discretization {
            Discretization::Paper => (p.k_int, p.r_min),
            Discretization::LengthWeighted => {
                let (ra, rb) = (self.bubbles[j].radius, self.bubbles[j + 1].radius);
                let s_ref = 2.0 * p.r_max - p.d_ol;
                let lo = (ra - rb).abs();
                let hi = ra + rb - p.d_ol;
                // hi − lo = 2 min(r) − d_ol ≥ 2 r_min − d_ol > 0 (validated).
                let width = (hi - lo).max(2.0 * p.r_min - p.d_ol);
                (p.k_int * s_ref / width, lo)
            }
        }
    }

    /// Lines 17–18: removes redundant free bubbles (Eq. 20 both neighbours, Eq. 21 with
    /// `removal_margin`), unless that disconnects the band.
    fn remove_redundant(&mut self) -> usize {
        let d_ol = self.params.d_ol;
        let mut removed = 0;
        let mut i = 1;
        while i + 1 < self.bubbles.len() {
            if self.is_fixed(i) {
                i += 1;
                continue;
            }
            let (a, b, c) = (self.bubbles[i - 1], self.bubbles[i], self.bubbles[i + 1]);
            let redundant = is_covered_by(&b.center, b.radius, &a.center, a.radius)
                || is_covered_by(&b.center, b.radius, &c.center, c.radius)
                || neighbours_overlap(
                    &a.center,
                    a.radius,
                    &b.center,
                    &c.center,
                    c.radius,
                    d_ol + self.params.removal_margin,
                );
            // Never remove a bubble whose neighbours would then be disconnected (Eq. 22): a
            // bubble covered by one neighbour (Eq. 20) but not yet connected to the other is
            // still needed, or midpoint insertion and Eq. (20) undo each other forever.
            let keeps_connection = !is_disconnected(&a.center, a.radius, &c.center, c.radius, d_ol);
            if redundant && keeps_connection {
                self.remove_bubble(i);
                removed += 1;
            } else {
                i += 1;
            }
        }
        removed
    }

    /// Lines 19–20: inserts a bubble at the midpoint of every disconnected pair (Eq. 22),
    /// except at gaps recorded as unjoinable (module docs); records the gaps next to a
    /// waypoint it joins in `tried`.
    fn insert_disconnected(&mut self, ctx: &Ctx<'_>, flags: &mut Flags) -> usize {
        let d_ol = ctx.params.d_ol;
        let mut inserted = 0;
        let mut i = 1;
        while i < self.bubbles.len() {
            let (a, b) = (self.bubbles[i - 1], self.bubbles[i]);
            if is_disconnected(&a.center, a.radius, &b.center, b.radius, d_ol) {
                // A gap next to a waypoint whose insertion the relaxation undid is left
                // disconnected while its bubbles intersect (module docs).
                let length = (b.center - a.center).norm();
                let key = self.gap_key(i);
                if let Some(key) = key
                    && self.is_unjoinable(key, i)
                {
                    i += 1;
                    continue;
                }
                if self.bubbles.len() >= ctx.params.max_bubbles {
                    flags.bubble_limit = true;
                    break;
                }
                let mid = (a.center + b.center) * 0.5;
                self.insert_bubble(
                    i,
                    Bubble {
                        center: mid,
                        radius: ctx.params.r_min,
                        is_waypoint: false,
                    },
                );
                let e = self.evaluate(ctx, i, flags);
                self.apply_eval(i, &e);
                if let Some(key) = key
                    && !self.tried.iter().any(|t| t.key == key)
                {
                    self.tried.push(GapMemo {
                        key,
                        length,
                        age: 0,
                    });
                }
                inserted += 1;
                // re-check the first half (i−1, i) on the next pass of the loop
            } else {
                i += 1;
            }
        }
        inserted
    }

    /// `true` when the gap `(i − 1, i)`, named `key`, is not to be joined: the relaxation
    /// undid an insertion there before, and its bubbles still intersect (module docs).
    fn is_unjoinable(&self, key: GapKey, i: usize) -> bool {
        let (a, b) = (self.bubbles[i - 1], self.bubbles[i]);
        self.unjoinable.contains(&key) && (b.center - a.center).norm() < a.radius + b.radius
    }

    /// After a relaxation (and removal): a gap next to a waypoint that an insertion joined
    /// (`tried`) and that is disconnected again, no shorter (within `tolerance`) than before
    /// the insertion, was undone by the relaxation: it is recorded as unjoinable. A gap that
    /// is disconnected but shorter made progress and is forgotten, as is one still connected
    /// at the end of the update after the insertion's.
    fn note_undone_insertions(&mut self, d_ol: f64, tolerance: f64) {
        let mut tried = core::mem::take(&mut self.tried);
        tried.retain(|t| {
            let Some(i) = self.gap_index(t.key) else {
                return false;
            };
            let Some(length) = self.disconnected_length(i, d_ol) else {
                return true;
            };
            if length >= t.length - tolerance && !self.unjoinable.contains(&t.key) {
                self.unjoinable.push(t.key);
            }
            false
        });
        self.tried = tried;
    }

    /// The name of the gap between bubbles `i − 1` and `i` when one of them is a waypoint
    /// (the gap before bubble `i` if both are) and neither is the vehicle's.
    fn gap_key(&self, i: usize) -> Option<GapKey> {
        let (w, side) = if i < 2 {
            return None;
        } else if self.bubbles[i].is_waypoint {
            (i, Side::Before)
        } else if self.bubbles[i - 1].is_waypoint {
            (i - 1, Side::After)
        } else {
            return None;
        };
        let waypoint_from_end = self.bubbles[w + 1..]
            .iter()
            .filter(|b| b.is_waypoint)
            .count();
        Some(GapKey {
            waypoint_from_end,
            side,
        })
    }

    /// The index `i` of the gap `(i − 1, i)` named `key`, if the band has that gap.
    fn gap_index(&self, key: GapKey) -> Option<usize> {
        let (w, _) = self
            .bubbles
            .iter()
            .enumerate()
            .rev()
            .filter(|(_, b)| b.is_waypoint)
            .nth(key.waypoint_from_end)?;
        match key.side {
            Side::Before => (w > 1).then_some(w),
            Side::After => (w + 1 < self.bubbles.len()).then_some(w + 1),
        }
    }

    /// The length of the gap `(i − 1, i)` \[m\] if it is disconnected (Eq. 22).
    fn disconnected_length(&self, i: usize, d_ol: f64) -> Option<f64> {
        let (a, b) = (self.bubbles[i - 1], self.bubbles[i]);
        is_disconnected(&a.center, a.radius, &b.center, b.radius, d_ol)
            .then(|| (b.center - a.center).norm())
    }

    /// Exact minimum clearance of the polyline (see [`UpdateReport::min_clearance`]).
    fn polyline_clearance(&self, ctx: &Ctx<'_>, clearance: &[f64]) -> f64 {
        let mut best = f64::INFINITY;
        for c in clearance {
            best = best.min(*c);
        }
        // The seafloor, exactly along every segment (vertical clearance `z_max − z`: linear
        // along a segment over a flat floor, piecewise quadratic over a grid).
        best = best.min(self.seafloor_clearance(ctx));
        for (i, w) in self.bubbles.windows(2).enumerate() {
            let (a, b) = (w[0].center, w[1].center);
            let half = (b - a).norm() * 0.5;
            let lb = clearance[i].min(clearance[i + 1]).min(ctx.range) - half;
            if lb >= best {
                continue;
            }
            let margin = best.min(ctx.range).max(0.0);
            let lo = a.inf(&b) - Vec3::repeat(margin);
            let hi = a.sup(&b) + Vec3::repeat(margin);
            let seg = Segment::new(to_glam(&a), to_glam(&b));
            ctx.obstacles.for_each_in_box(&lo, &hi, |_, o| {
                let d = if let Some(ball) = o.shape.as_ball() {
                    let c = crate::numerics::from_glam(o.pose.translation);
                    point_segment_distance(&c, &a, &b) - ball.radius
                } else {
                    // Only a distance below `best` changes it: a mesh's descent stops there.
                    match o.segment_distance_below(&seg, best.min(f64::MAX)) {
                        Some(Some(d)) => d,
                        Some(None) | None => return,
                    }
                };
                if d.is_finite() {
                    best = best.min(d);
                }
            });
        }
        best
    }

    /// [`UpdateReport::min_clearance`] under [`ObstacleMotion::Predict`]: every segment
    /// against the volume each obstacle sweeps over the segment's arrival-time window (the
    /// union of its two bubbles' windows; [`Obstacle::segment_swept_distance`], a lower
    /// bound of the clearance of a vehicle running along the segment in that window), the
    /// seafloor as for the paper's band, and `clearance` (the bubbles' swept clearances,
    /// the vehicle's present one).
    ///
    /// [`Obstacle::segment_swept_distance`]: crate::Obstacle::segment_swept_distance
    ///
    /// Returns that minimum and the one of the vehicle's bubble and first segment only (its
    /// window starts now: what `Blocked(Collision)` is judged on).
    fn spacetime_polyline_clearance(
        &self,
        ctx: &Ctx<'_>,
        pred: &Prediction,
        clearance: &[f64],
    ) -> (f64, f64) {
        let mut first = clearance.first().copied().unwrap_or(f64::INFINITY);
        let mut best = clearance.iter().copied().fold(f64::INFINITY, f64::min);
        best = best.min(self.seafloor_clearance(ctx));
        // A segment that provably cannot lower `best` is skipped (issue 13 §4): with its
        // window the union of its bubbles' windows, a point x of it is, from every obstacle's
        // swept volume, at least min(c_i − ‖x − p_i‖ − σ (t1_{i+1} − t1_i), c_{i+1} −
        // ‖x − p_{i+1}‖) away (1-Lipschitz distances; bubble i's clearance was grown over a
        // shorter window), so at least that minimum minus the segment's length. Bubble
        // clearances see nets at their window's middle, so only while every net stands still.
        let nets_still = ctx
            .obstacles
            .iter()
            .all(|(_, o)| o.kind != ObstacleKind::Net || o.velocity == Vec3::zeros());
        for i in 0..self.bubbles.len().saturating_sub(1) {
            let (a, b) = (self.bubbles[i].center, self.bubbles[i + 1].center);
            let (t0, t1) = (self.window(i, pred).0, self.window(i + 1, pred).1);
            if i > 0 && nets_still {
                let grown = ctx.reach * (t1 - self.window(i, pred).1).max(0.0);
                let lb =
                    (clearance[i] - grown).min(clearance[i + 1]).min(ctx.range) - (b - a).norm();
                // A micrometre of margin for the rounding of the exact queries.
                if lb - 1e-6 >= best {
                    continue;
                }
            }
            let margin = best.min(ctx.range).max(0.0) + ctx.reach * t1;
            let lo = a.inf(&b) - Vec3::repeat(margin);
            let hi = a.sup(&b) + Vec3::repeat(margin);
            let margin = if i == 0 {
                ctx.range + ctx.reach * t1
            } else {
                margin
            };
            let lo = if i == 0 {
                a.inf(&b) - Vec3::repeat(margin)
            } else {
                lo
            };
            let hi = if i == 0 {
                a.sup(&b) + Vec3::repeat(margin)
            } else {
                hi
            };
            ctx.obstacles
                .for_each_in_box_with_sigma(&lo, &hi, |_, o, sigma| {
                    // Only a distance below `best` (below `first` for the first segment)
                    // changes anything: a mesh's descent stops there (issue 13 §4).
                    let limit = if i == 0 { first.max(best) } else { best };
                    let limit = if limit < f64::MAX { limit } else { f64::MAX };
                    if let Some(d) = o.segment_swept_distance_below(&a, &b, t0, t1, sigma, limit) {
                        best = best.min(d);
                        if i == 0 {
                            first = first.min(d);
                        }
                    }
                });
            if i == 0
                && let Some(c) = ctx.seafloor.min_clearance_on_segment(&a, &b)
            {
                first = first.min(c);
            }
        }
        (best, first)
    }

    /// `true` when the vehicle's bubble or a waypoint's is inside a solid (signed clearance
    /// below zero; nets are unsigned and never count).
    /// Under [`ObstacleMotion::Predict`] the vehicle's bubble is judged where the obstacles
    /// are now, a waypoint's at its arrival time (inside a swept volume).
    fn fixed_bubble_in_solid(&self, ctx: &Ctx<'_>) -> bool {
        self.bubbles
            .iter()
            .zip(self.clearance.iter())
            .enumerate()
            .any(|(i, (b, c))| {
                if i == 0 && ctx.predict.is_some() {
                    self.present_clearance(ctx, &b.center) < 0.0
                } else {
                    (i == 0 || b.is_waypoint) && *c < 0.0
                }
            })
    }

    /// Exact clearance \[m\] of `p` to the obstacles where they are now (solids signed, nets
    /// unsigned; `∞` beyond the influence range), as [`Band::evaluate`] computes it for the
    /// paper's band.
    fn present_clearance(&self, ctx: &Ctx<'_>, p: &Vec3) -> f64 {
        let mut best = f64::INFINITY;
        ctx.obstacles.for_each_near(p, ctx.range, |_, o| {
            if let Bounded::Within(q) = o.query_within(p, ctx.range)
                && q.distance <= ctx.range
            {
                best = best.min(q.distance);
            }
        });
        best
    }

    /// `true` when some bubble is closer than `d_safe` to the swept volume of a moving
    /// obstacle (velocity or uncertainty not zero) over its arrival-time window.
    fn predicts_conflict(&self, ctx: &Ctx<'_>, pred: &Prediction) -> bool {
        let d_safe = ctx.params.d_safe;
        (0..self.bubbles.len()).any(|i| {
            let p = self.bubbles[i].center;
            let (t0, t1) = self.window(i, pred);
            let r = Vec3::repeat(ctx.range + ctx.reach * t1);
            let mut conflict = false;
            ctx.obstacles
                .for_each_in_box_with_sigma(&(p - r), &(p + r), |_, o, sigma| {
                    let moving = o.velocity != Vec3::zeros() || sigma > 0.0;
                    if moving
                        && o.kind == ObstacleKind::Solid
                        && let Some(q) = o.query_swept(&p, t0, t1, sigma)
                    {
                        conflict |= q.distance < d_safe;
                    }
                });
            conflict
        })
    }

    /// The report's clearance and status of the band as it is (after an update or a reseed).
    /// Under [`ObstacleMotion::Predict`] the collision and in-obstacle checks use the present
    /// geometry, and a predicted conflict is looked for.
    fn judge(&self, ctx: &Ctx<'_>, mut flags: Flags) -> (f64, BandStatus) {
        let (min_clearance, spacetime) = match ctx.predict {
            None => (self.polyline_clearance(ctx, &self.clearance), None),
            Some(pred) => {
                flags.predicted_conflict = self.predicts_conflict(ctx, &pred);
                // The vehicle is judged where the obstacles are now; every other bubble at
                // its arrival time (module docs).
                let mut c = self.clearance.clone();
                if let Some(b) = self.bubbles.first() {
                    c[0] = self.present_clearance(ctx, &b.center);
                }
                let (all, first) = self.spacetime_polyline_clearance(ctx, &pred, &c);
                // A collision predicted beyond the vehicle's first segment is a conflict,
                // not (yet) a collision.
                flags.predicted_conflict |= all <= 0.0;
                (all, Some((c, first)))
            }
        };
        let (clearance, judged) = match &spacetime {
            Some((c, first)) => (c.as_slice(), *first),
            None => (self.clearance.as_slice(), min_clearance),
        };
        let disconnected = self.bubbles.windows(2).any(|w| {
            is_disconnected(
                &w[0].center,
                w[0].radius,
                &w[1].center,
                w[1].radius,
                ctx.params.d_ol,
            )
        });
        let status = self.status(judged, disconnected, flags, clearance);
        (min_clearance, status)
    }

    fn status(
        &self,
        min_clearance: f64,
        disconnected: bool,
        flags: Flags,
        clearance: &[f64],
    ) -> BandStatus {
        // Vehicle or a waypoint inside a solid? (Bubble clearances are signed for solids and
        // unsigned for nets, so a negative one means inside a solid.)
        if clearance.first().is_some_and(|c| *c < 0.0) {
            return BandStatus::Blocked(BlockedReason::VehicleInObstacle);
        }
        let mut wp = 0;
        for (b, c) in self.bubbles.iter().zip(clearance.iter()) {
            if b.is_waypoint {
                if *c < 0.0 {
                    return BandStatus::Blocked(BlockedReason::WaypointInObstacle { index: wp });
                }
                wp += 1;
            }
        }
        if min_clearance <= 0.0 {
            return BandStatus::Blocked(BlockedReason::Collision);
        }
        // The sea surface bounds C_space (Eq. 3, `z ≥ 0`). The polyline is linear between
        // bubbles, so it is below the surface iff every bubble is; the vehicle's own bubble is
        // not judged (a vehicle at the surface may read a slightly negative depth).
        if self.bubbles.iter().skip(1).any(|b| b.center.z < 0.0) {
            return BandStatus::Blocked(BlockedReason::AboveSurface);
        }
        if flags.predicted_conflict {
            BandStatus::Degraded(DegradedReason::PredictedConflict)
        } else if disconnected {
            BandStatus::Degraded(DegradedReason::Disconnected)
        } else if flags.bubble_limit {
            BandStatus::Degraded(DegradedReason::BubbleLimit)
        } else if flags.not_converged {
            BandStatus::Degraded(DegradedReason::NotConverged)
        } else if flags.degenerate {
            BandStatus::Degraded(DegradedReason::DegenerateGeometry)
        } else if flags.invalid_obstacle {
            BandStatus::Degraded(DegradedReason::InvalidObstacle)
        } else {
            BandStatus::Ok
        }
    }
}

/// [`ObstacleMotion::Predict`] only: the least weight of a bubble's external forces under
/// [`Discretization::LengthWeighted`], from its clearance `c` \[m\] to the swept volumes of the
/// moving solids (`f64::INFINITY` when none is in range; then 0, and the length share alone
/// weights the forces, as in the paper's band).
///
/// Weighted by its share of band length (`share / s_ref`, 0.06 for the 0.6 m gaps of
/// `r_min` bubbles in the simulation preset), a bubble's Eq. (13) repulsion is far weaker than
/// the springs' pull towards the straight line between its neighbours, and the band comes
/// to rest *inside* `d_safe` of a moving obstacle's swept volume: measured on the random
/// crossings of `sweeps/static-vs-predicted.toml`, the bubbles next to the vehicle sat at
/// `c ≈ 0` for seconds while the ball passed over them. A static obstacle lets the band settle
/// over many updates as the vehicle approaches; a crossing one arrives within a few
/// seconds, at up to `U_max`. So a bubble whose clearance to a moving solid is below
/// `r_min + d_safe` (where Eq. 19 has already shrunk it to `r_min`) gets more of its force,
/// linearly up to all of it at `c ≤ d_safe`:
/// `w ≥ clamp((r_min + d_safe − c) / r_min, 0, 1)`. Continuous in `c`; the curvature
/// estimate `c_i` of the step rule is weighted alike, so the step stays a damped Newton step.
fn tight_weight(c: f64, params: &BandParams) -> f64 {
    if c.is_nan() {
        return 0.0;
    }
    ((params.r_min + params.d_safe - c) / params.r_min).clamp(0.0, 1.0)
}

/// Distance from `p` to the segment `[a, b]` \[m\].
fn point_segment_distance(p: &Vec3, a: &Vec3, b: &Vec3) -> f64 {
    (p - crate::obstacle::closest_on_segment(p, a, b)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn point_segment_distance_by_hand() {
        let a = Vec3::new(0.0, 0.0, 0.0);
        let b = Vec3::new(10.0, 0.0, 0.0);
        assert!((point_segment_distance(&Vec3::new(5.0, 3.0, 4.0), &a, &b) - 5.0).abs() < 1e-12);
        assert!((point_segment_distance(&Vec3::new(-3.0, 4.0, 0.0), &a, &b) - 5.0).abs() < 1e-12);
        assert!(
            (point_segment_distance(&Vec3::new(1.0, 1.0, 0.0), &a, &a) - 2f64.sqrt()).abs() < 1e-12
        );
    }

    #[test]
    fn new_rejects_non_finite() {
        let e = Band::new(BandParams::field(), Vec3::new(f64::NAN, 0.0, 0.0), &[]).unwrap_err();
        assert!(matches!(
            e,
            BandError::NotFinite {
                what: "vehicle",
                ..
            }
        ));
        let e = Band::new(
            BandParams::field(),
            Vec3::zeros(),
            &[Vec3::x(), Vec3::new(0.0, f64::INFINITY, 0.0)],
        )
        .unwrap_err();
        assert!(matches!(e, BandError::NotFinite { index: Some(1), .. }));
        let bad = BandParams {
            r_min: -1.0,
            ..BandParams::field()
        };
        assert!(matches!(
            Band::new(bad, Vec3::zeros(), &[]),
            Err(BandError::Params(_))
        ));
    }
}
