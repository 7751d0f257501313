//! The stable entity layout of a seaband recording (documented in `sim/README.md`).
//!
//! The layout itself is [`seaband_gnc::layout`] (plain `&str`, shared with the driver's
//! live stream); this module re-exports it and turns its paths into Rerun's
//! [`EntityPath`]. Paths built from user-given names (obstacles, thrusters, EKF states) go
//! through [`EntityPath`]'s own escaping, so a name with spaces or slashes stays
//! one path part.

use rerun::{EntityPath, EntityPathPart};
use seaband_gnc::layout;

pub use seaband_gnc::layout::{
    BAND_PATH, BUBBLES, CLEARANCE, EKF, EVENTS, FORCE_KINDS, FORCES, HEADING, NET_PEN, OBSTACLES,
    PLANNER, SEA_SURFACE, SEAFLOOR, THRUSTERS, TRAJECTORY, VEHICLE, VELOCITY, WAYPOINTS, WORLD,
};

/// The one timeline of a recording: simulated time (s).
pub const TIMELINE: &str = layout::SIM_TIMELINE;

/// One [`EntityPathPart`] per part of a [`layout`] path.
fn entity(parts: Vec<&str>) -> EntityPath {
    EntityPath::new(parts.into_iter().map(EntityPathPart::new).collect())
}

/// Build a path from a fixed prefix (`a/b/c`, no escaping needed) and named parts.
pub fn join(prefix: &str, parts: &[&str]) -> EntityPath {
    entity(layout::parts(prefix, parts))
}

/// `world/obstacles/<name>`.
pub fn obstacle(name: &str) -> EntityPath {
    entity(layout::obstacle(name))
}

/// `plots/clearance/<name>`.
pub fn clearance(name: &str) -> EntityPath {
    entity(layout::clearance(name))
}

/// `plots/thrusters/<name>/<field>` with `field` `force` or `saturated`.
pub fn thruster(name: &str, field: &str) -> EntityPath {
    entity(layout::thruster(name, field))
}

/// `plots/ekf/<state>/<field>` with `field` one of `estimate`, `truth`,
/// `plus_2sigma`, `minus_2sigma`.
pub fn ekf(state: &str, field: &str) -> EntityPath {
    entity(layout::ekf(state, field))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_stay_single_parts() {
        assert_eq!(obstacle("O1").to_string(), "/world/obstacles/O1");
        assert_eq!(obstacle("a/b").len(), 3);
        assert_eq!(thruster("vertical left", "force").len(), 4);
        assert_eq!(
            ekf("x", "plus_2sigma").to_string(),
            "/plots/ekf/x/plus_2sigma"
        );
    }
}
