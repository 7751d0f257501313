//! Rerun recording of a run (feature `rerun`): the [`RerunSink`] turns the plain
//! telemetry of [`crate::telemetry`] into a Rerun recording, live in a viewer or
//! saved as an `.rrd` file.
//!
//! What it shows is what the paper's figures show, and more:
//!
//! * a 3D scene in the world's NED frame, the right way up (Figs. 4, 6, 12, 14, 16,
//!   17): the vehicle, the band's bubbles coloured by radius and its path, the
//!   waypoints with their acceptance spheres, every obstacle in its real shape
//!   moving as it moves, the net pen deforming, the sea surface and seafloor, the
//!   vehicle's trajectory coloured by depth, and (hidden until toggled on) the
//!   artificial forces on each bubble by kind, Eqs. (10), (13), (15), (17), (31);
//! * time series: references against responses for `u, v, w, ψ` and the clearance
//!   to each obstacle with `d_safe` drawn (Figs. 5, 7, 13, 15, 18), thruster forces
//!   and saturation flags, EKF estimates against truth with ±2σ (Sec. 4.3),
//!   planner update time and bubble count;
//! * a text log of events (waypoint reached, collision, planner status changes,
//!   sensor arrivals and dropouts, expectations);
//! * a blueprint that opens the viewer laid out like the paper: the 3D view large,
//!   the plots beside it in tabs.
//!
//! The entity layout is stable and documented in `sim/README.md`; its paths are the
//! constants and functions of [`paths`]. There is one timeline, [`paths::TIMELINE`]
//! (`sim_time`, simulated seconds).
//!
//! How it stays cheap: static things are logged once, static; per-step data is
//! buffered and sent in batches as one column per entity ([`RecordingOptions`]);
//! the blueprint is logged by hand (module `blueprint`) because the 0.36 Rust
//! blueprint API cannot set the camera, the grid or per-entity visibility.
//!
//! What it is not: it does not run anything. The GNC loop builds the
//! [`Scene`](crate::telemetry::Scene) and [`Snapshot`](crate::telemetry::Snapshot)s
//! and calls the sink; with [`RerunTarget::Off`] there is no sink at all, so a run
//! without recording pays nothing for it.
//!
//! ```no_run
//! use seaband_sim::recording::{RerunSink, RerunTarget};
//! use seaband_sim::telemetry::{Scene, Snapshot, TelemetrySink};
//!
//! let target: RerunTarget = "save=runs/demo.rrd".parse()?;
//! if let Some(mut sink) = RerunSink::new(target, "seaband", "demo")? {
//!     sink.begin(&Scene::default());
//!     sink.record(&Snapshot { time_s: 0.1, ..Snapshot::default() });
//!     sink.finish();
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod blueprint;
mod colors;
mod geometry;
mod options;
pub mod paths;
mod rows;
mod series;
mod sink;
mod target;

pub use options::RecordingOptions;
pub use sink::RerunSink;
pub use target::{ParseTargetError, RerunTarget, save_under};

/// Why a recording could not be started.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The directory that should hold the `.rrd` file could not be created.
    #[error("cannot create the directory `{path}` for the recording: {source}")]
    CreateDir {
        /// The directory.
        path: std::path::PathBuf,
        /// What the file system said.
        source: std::io::Error,
    },
    /// The application id is empty.
    #[error("the Rerun application id must not be empty")]
    EmptyApplicationId,
    /// No viewer accepted the connection of `--rerun connect`.
    #[error(
        "no Rerun viewer answered at {url} within {waited_s:.1} s; start one with `rerun` (pip install rerun-sdk==0.36.3) or use --rerun save=FILE"
    )]
    NoViewer {
        /// The URL tried.
        url: String,
        /// How long it waited (s).
        waited_s: f64,
    },
    /// Rerun refused to open the sink (file, viewer connection or spawned viewer).
    #[error("cannot start the Rerun recording ({target}){hint}")]
    Start {
        /// The target that failed, as given on the command line (`save=…`, `spawn`, …).
        target: String,
        /// Rerun's error.
        source: rerun::RecordingStreamError,
        /// A hint for the user (may be empty).
        hint: &'static str,
    },
}
