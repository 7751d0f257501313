//! The Rerun entity layout of a seaband recording, shared by the simulator's
//! recording (`seaband_sim::recording::paths`) and the driver's live stream
//! (`seaband-driver`, feature `rerun`), so a field run and a simulated one look the
//! same in the viewer. Documented for users in `sim/README.md`.
//!
//! Plain `&str` data, no Rerun: each user turns [`parts`] into its `rerun::EntityPath`
//! (one `EntityPathPart` per part, so a user-given name with spaces or slashes stays
//! one part). The paths are NED (x north, y east, z down) under [`WORLD`].
//!
//! Where a recording goes is parsed here too, once: [`RerunTarget`] (`off`, `spawn`,
//! `connect[=URL]`, `save=FILE`) is the simulator's `--rerun` value and the driver's
//! `[log] rerun` key.

use alloc::vec::Vec;

mod target;
pub use target::{ParseTargetError, RerunTarget};

/// The simulator's one timeline: simulated time (s).
pub const SIM_TIMELINE: &str = "sim_time";
/// The driver's one timeline: the vehicle's clock (`time_boot_ms`, in s).
pub const VEHICLE_TIMELINE: &str = "vehicle_time";

/// Root of the 3D scene; carries the view coordinates (NED: x forward/north,
/// y right/east, z down), static.
pub const WORLD: &str = "world";
/// The vehicle: transform per step, box of its size and body axes (static).
pub const VEHICLE: &str = "world/vehicle";
/// The band's bubbles: ellipsoids with their radii (Eq. 19), per step.
pub const BUBBLES: &str = "world/band/bubbles";
/// The band's path through the bubble centres: one line strip per step.
pub const BAND_PATH: &str = "world/band/path";
/// Parent of the per-bubble force arrows (hidden in the blueprint; toggle them on).
pub const FORCES: &str = "world/band/forces";
/// Kinds of force arrows, children of [`FORCES`]: Eqs. (10), (13), (15), (17), (31).
pub const FORCE_KINDS: [&str; 5] = ["internal", "obstacle", "surface", "seafloor", "net"];
/// Waypoints (points, labelled `w1…`) and their acceptance spheres, static.
pub const WAYPOINTS: &str = "world/waypoints";
/// Parent of the obstacles `world/obstacles/<name>` ([`obstacle`]).
pub const OBSTACLES: &str = "world/obstacles";
/// The net pen (mesh; vertices per step when it deforms). With several nets each
/// is `world/net_pen/<name>`.
pub const NET_PEN: &str = "world/net_pen";
/// The sea surface (translucent plane at `z = 0`), static.
pub const SEA_SURFACE: &str = "world/sea_surface";
/// The seafloor (plane or heightfield mesh), static.
pub const SEAFLOOR: &str = "world/seafloor";
/// The vehicle's trajectory: one segment per step, coloured by depth.
pub const TRAJECTORY: &str = "world/trajectory";
/// The text log of events.
pub const EVENTS: &str = "events";

/// Surge, sway, heave reference/response: `plots/velocity/{u,v,w}/{reference,response}` (m/s).
pub const VELOCITY: &str = "plots/velocity";
/// Heading reference/response: `plots/heading/{reference,response}` (rad, each
/// unwrapped: continuous through ±π).
pub const HEADING: &str = "plots/heading";
/// Clearances `plots/clearance/<obstacle>` ([`clearance`]), `plots/clearance/d_safe`,
/// `plots/clearance/seafloor` (m).
pub const CLEARANCE: &str = "plots/clearance";
/// Thrusters `plots/thrusters/<name>/{force,saturated}` (N; 0 or 1), [`thruster`].
pub const THRUSTERS: &str = "plots/thrusters";
/// EKF `plots/ekf/<state>/{estimate,truth,plus_2sigma,minus_2sigma}` (state units), [`ekf`].
pub const EKF: &str = "plots/ekf";
/// Planner `plots/planner/{update_time_ms,bubbles}` (ms; count).
pub const PLANNER: &str = "plots/planner";

/// The parts of a path: a fixed prefix split at `/` (`a/b/c`, empty parts dropped),
/// then `names`, each one part whatever it contains.
pub fn parts<'a>(prefix: &'a str, names: &[&'a str]) -> Vec<&'a str> {
    prefix
        .split('/')
        .filter(|p| !p.is_empty())
        .chain(names.iter().copied())
        .collect()
}

/// `world/obstacles/<name>`.
pub fn obstacle(name: &str) -> Vec<&str> {
    parts(OBSTACLES, &[name])
}

/// `plots/clearance/<name>`.
pub fn clearance(name: &str) -> Vec<&str> {
    parts(CLEARANCE, &[name])
}

/// `plots/thrusters/<name>/<field>` with `field` `force` or `saturated`.
pub fn thruster<'a>(name: &'a str, field: &'a str) -> Vec<&'a str> {
    parts(THRUSTERS, &[name, field])
}

/// `plots/ekf/<state>/<field>` with `field` one of `estimate`, `truth`,
/// `plus_2sigma`, `minus_2sigma`.
pub fn ekf<'a>(state: &'a str, field: &'a str) -> Vec<&'a str> {
    parts(EKF, &[state, field])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_stay_single_parts() {
        assert_eq!(obstacle("O1"), ["world", "obstacles", "O1"]);
        assert_eq!(obstacle("a/b"), ["world", "obstacles", "a/b"]);
        assert_eq!(
            thruster("vertical left", "force"),
            ["plots", "thrusters", "vertical left", "force"]
        );
        assert_eq!(
            ekf("x", "plus_2sigma"),
            ["plots", "ekf", "x", "plus_2sigma"]
        );
        assert_eq!(parts("/world//band/", &[]), ["world", "band"]);
    }
}
