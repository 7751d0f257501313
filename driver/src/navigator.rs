//! The planning step behind a small trait, so the I/O, failsafes and loop are
//! testable without the planner, and the planner without I/O.
//!
//! [`crate::band_nav::BandNavigator`] is the real one: the simulator's pilot
//! ([`seaband_gnc::Pilot`]: the elastic band of Sec. 3 with its fallback, the
//! guidance law of Sec. 4.1, the reference models and the GSTA).

use nalgebra::Vector3;
use seaband_gnc::{NavState, Target};

use crate::feeds::ObstacleTable;

/// The planner's verdict on this cycle.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "snake_case", tag = "status", content = "detail")]
pub enum NavStatus {
    /// A valid path; follow it.
    Ok,
    /// A path, but something was capped (iterations, bubbles); still followed.
    Degraded(String),
    /// No free path: the driver holds.
    Blocked(String),
    /// No waypoints left.
    Done,
}

/// One planning step's output.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct NavOutput {
    /// Status.
    pub status: NavStatus,
    /// Desired velocity (m/s, world NED): `R_z(χ_d) R_y(Γ_d) [U_d, 0, 0]ᵀ`, Eq. (23)–(25).
    pub velocity_world: [f64; 3],
    /// Desired heading ψ_d = χ_d (rad), Sec. 4.1.
    pub heading: f64,
    /// Desired speed U_d (m/s), Eq. (26) or (32).
    pub speed: f64,
    /// The same setpoint for the reference models ([`Navigator::force`]): the body velocity
    /// of Eq. (23) and the heading, `None` while the heading is held.
    #[serde(skip)]
    pub target: Target,
    /// The waypoint currently steered for (m, world NED).
    pub target_waypoint: Option<[f64; 3]>,
    /// Waypoints not yet reached.
    pub remaining_waypoints: usize,
    /// Waypoints reached this step.
    pub waypoints_reached: usize,
    /// Bubbles on the band.
    pub bubbles: usize,
    /// Smallest clearance of a bubble to an obstacle (m), if any obstacle.
    pub min_clearance: Option<f64>,
    /// Bubble centres and radii `[x, y, z, r]` (m), for logging/visualisation.
    #[serde(skip)]
    pub band: Vec<[f64; 4]>,
}

/// A planner + guidance law.
pub trait Navigator {
    /// Replaces the mission, starting from the vehicle at `position` with `heading` (rad).
    fn set_mission(&mut self, position: Vector3<f64>, heading: f64, waypoints: &[Vector3<f64>]);

    /// One planning step `dt` (s) after the previous one: band update with the current
    /// obstacles, the global fallback, then guidance.
    fn step(&mut self, dt: f64, nav: &NavState, obstacles: &ObstacleTable) -> NavOutput;

    /// `τ = [X, Y, Z, N]` (N, N·m, body FRD) for `MANUAL_CONTROL`: the reference models one
    /// step of `dt` (s) towards `target`, then the controller on `nav`; `None` without one.
    fn force(&mut self, dt: f64, nav: &NavState, target: &Target) -> Option<[f64; 4]>;

    /// The navigator has a force controller (required with `MANUAL_CONTROL`).
    fn has_controller(&self) -> bool;

    /// The thrusters known to have failed now (indexes in the vehicle file's order), all
    /// others healthy (issue 16 §2). A navigator without thruster faults ignores it.
    /// Returns a line on what it costs, or why the list was refused.
    fn set_failed_thrusters(&mut self, failed: &[usize]) -> Result<Option<String>, String> {
        let _ = failed;
        Ok(None)
    }
}
