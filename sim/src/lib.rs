//! # seaband-sim
//!
//! The simulator of seaband: a Rapier (f64) world in which an underwater vehicle moves
//! under the 4-DOF maneuvering model of the paper's Sec. 2 and App. A (added mass,
//! damping, Coriolis, restoring force, currents, JONSWAP waves, thrusters with
//! saturation and rate limits), among obstacles of any parry shape, moving or not, and a
//! deforming net pen; simulated sensors with seeded noise and dropouts; the world-file
//! format with its validation; the GNC loop that closes the planner, guidance, EKF and
//! controller around the vehicle; metrics and expectations; Rerun recordings (feature
//! `rerun`, on by default); and the `seaband` command line.
//!
//! It is not the planner (that is `seaband-planner`, which this crate calls), nor the
//! hardware driver (`seaband-driver`): it never talks to a real vehicle, only, for
//! software-in-the-loop tests, to a driver over MAVLink ([`sil`]).
//!
//! | module | what |
//! |---|---|
//! | [`hydro`] | the Rapier plugin: Eq. (1) applied to a rigid body |
//! | [`environment`] | current, waves |
//! | [`thrusters`] | allocation, saturation, rate limit, thruster faults, fault-tolerant allocation |
//! | [`faults`] | the world's `[[faults]]`, applied at their time (issue 16) |
//! | [`physics`] | the Rapier world: vehicle, obstacles, contacts |
//! | [`sensors`] | USBL, depth, compass, DVL, gyro, obstacle tracker; sensor faults |
//! | [`scenario`] | world files: format, validation, located errors (the `seaband-scenario` crate, re-exported) |
//! | [`build`] | from a world file to the objects of a run |
//! | [`motion`], [`net_pen`], [`obj`] | obstacle motions, the net pen, OBJ meshes |
//! | [`gnc`] | the loop of Fig. 3 / Fig. 11 |
//! | [`metrics`], [`report`] | what a run measured; summary, JSON, CSV |
//! | [`telemetry`], `recording` | plain-data telemetry; the Rerun sink |
//! | [`external`], [`sil`] | software in the loop |
//!
//! ```no_run
//! use seaband_sim::{build::build, gnc::{RunOptions, SimRun}, scenario::load_world};
//!
//! let world = load_world("worlds/field-virtual-obstacles.toml".as_ref())?;
//! let built = build(&world)?;
//! let mut run = SimRun::new(&built, &RunOptions::default())?;
//! while run.step()? {}
//! let out = run.finish();
//! assert!(out.metrics.passed, "{:#?}", out.metrics.expectations);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod build;
pub mod environment;
pub mod external;
pub mod faults;
pub mod gnc;
pub mod hydro;
pub mod metrics;
pub mod motion;
pub mod net_pen;
pub mod obj;
pub mod physics;
#[cfg(feature = "rerun")]
pub mod recording;
pub mod report;
pub mod rng;
pub mod sensors;
pub mod sil;
pub mod telemetry;
pub mod thrusters;

/// The world-file format: the `seaband-scenario` crate, re-exported so
/// `seaband_sim::scenario::...` paths keep working.
pub use seaband_scenario as scenario;

/// The world files (`*.toml`) of a directory, sorted by name.
pub fn worlds_in(dir: &std::path::Path) -> std::io::Result<Vec<std::path::PathBuf>> {
    let mut files: Vec<_> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}
