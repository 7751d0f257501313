//! # seaband-fieldcase
//!
//! One fixed run of [`seaband_gnc::Pilot`], the same bits everywhere: the paper's field case
//! of Sec. 6.2.2 (Argus Mini, field presets of Table 2 and Sec. 6.2, the balls O1 and O2,
//! the four waypoints of `worlds/field-virtual-obstacles.toml`) flown by a *kinematic*
//! vehicle that follows the pilot's reference models exactly (`ν = [v_d, ψ̇_d]`, `η̇ =
//! J(ψ) ν`, explicit Euler at the GNC step). There is no plant, no EKF, no waves or current:
//! the point is the pilot's arithmetic, not the vehicle's.
//!
//! [`replay`] is the second input: [`RECORDED_NAV_CSV`], 300 navigation states recorded
//! from the simulator's run of 6.2.2, fed to a fresh pilot open loop.
//!
//! The crate is `no_std` + `alloc` without its default `std` feature. The firmware in
//! `embedded/` (a Cortex-M7, `thumbv7em-none-eabihf`, run under QEMU) calls [`run`] and
//! [`replay`] and prints their digests over semihosting; the host test
//! `fieldcase/tests/digest.rs` and the example `host_digest` call the very same functions.
//! `scripts/qemu/run-firmware.sh` compares the two printouts ([`Digest::lines`] bit for bit,
//! [`ReplayDigest::lines`] to 1e-9).
//!
//! ```
//! let digest = seaband_fieldcase::run(50, |_, _| {}).unwrap();
//! assert_eq!(digest.steps, 50);
//! assert!(digest.tau_sum.iter().all(|t| t.is_finite()));
//! ```

#![cfg_attr(not(feature = "std"), no_std)]

extern crate alloc;

/// The pilot crate, for a caller that inspects the steps (the firmware does).
pub use seaband_gnc;

use alloc::format;
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::{Matrix4, Vector3, Vector4};
use seaband_autopilot::{GstaParams, HeadingReferenceParams, VelocityReferenceParams};
use seaband_gnc::{
    ControllerConfig, NavState, Pilot, PilotConfig, PilotError, PilotOutput, PilotStatus,
    body_to_world,
};
use seaband_planner::global::FallbackParams;
use seaband_planner::{BandParams, GuidanceParams, Obstacle, ObstacleSet, Seafloor, Vec3};
use seaband_vehicles::{AddedMassCoriolis, Thruster, VehicleModel};

/// The GNC step (s): the world's `gnc_rate_hz = 10`.
pub const DT_S: f64 = 0.1;

/// The vehicle's start (m, NED) and heading (rad, 90° = east), as in the world file.
pub const START: [f64; 4] = [8.0, 13.0, 3.0, core::f64::consts::FRAC_PI_2];

/// The mission (m, NED), Sec. 6.2.2.
pub const WAYPOINTS: [[f64; 3]; 4] = [
    [8.0, 15.0, 3.0],
    [8.0, 22.0, 3.0],
    [2.0, 20.0, 3.0],
    [4.0, 12.0, 3.0],
];

/// The virtual obstacles O1 and O2 (centre m NED, radius m), Sec. 6.2.2.
pub const OBSTACLES: [([f64; 3], f64); 2] = [([8.0, 19.0, 2.0], 1.0), ([3.0, 15.0, 4.0], 1.0)];

/// Steps the firmware and the host run by default: 370 s at [`DT_S`]. The kinematic vehicle
/// pops the last waypoint at step 3511 with the pilot's estimate pop fraction (0.5 r_a: it
/// creeps the last half metre at U_min), then the pilot holds. (Popping on r_a itself, it
/// finished at step 3260, and the default was 3500.)
pub const DEFAULT_STEPS: usize = 3700;

/// The flat seafloor of the world (m, positive down).
pub const SEAFLOOR_DEPTH_M: f64 = 30.0;

/// The Argus Mini of App. A, written out (the firmware has no URDF loader): the same numbers
/// as `vehicles/argus_mini.urdf`, which a test checks against the loader. Only what the
/// controller reads is given: the mass, damping and restoring terms and the six thrusters
/// (the GSTA takes its force envelope from them), no collision shapes.
pub fn argus_mini() -> VehicleModel {
    VehicleModel {
        name: "argus_mini".into(),
        m_rb: Matrix4::from_diagonal(&Vector4::new(90.0, 90.0, 90.0, 13.0)),
        m_a: Matrix4::from_diagonal(&Vector4::new(54.0, 72.0, 360.0, 5.2)),
        added_mass_coriolis: AddedMassCoriolis::default(),
        d_linear: Vector4::new(250.0, 200.0, 175.0, 15.0),
        d_quadratic: Vector4::new(350.0, 350.0, 400.0, 75.0),
        weight_n: 882.9,
        buoyancy_n: 882.9 + -0.91,
        thrusters: argus_mini_thrusters(),
        collision: Vec::new(),
    }
}

/// The Argus Mini's six thrusters in the body frame (FRD): four horizontal at ±35°, two
/// vertical; −85 N to 117.5 N, rate-limited to 176.25 N/s (App. A).
fn argus_mini_thrusters() -> Vec<Thruster> {
    const C: f64 = 0.8191520442889919; // cos 35°
    const S: f64 = 0.5735764363510462; // sin 35°
    let thruster = |i: usize, p: [f64; 3], d: [f64; 3]| Thruster {
        name: format!("thruster{i}_joint"),
        position_body: Vector3::new(p[0], p[1], p[2]),
        direction_body: Vector3::new(d[0], d[1], d[2]),
        f_min: -85.0,
        f_max: 117.5,
        rate_limit_n_per_s: Some(176.25),
    };
    vec![
        thruster(1, [0.202, -0.216, -0.1], [C, S, 0.0]),
        thruster(2, [-0.202, 0.216, -0.1], [C, -S, 0.0]),
        thruster(3, [0.195, -0.265, 0.1], [C, -S, 0.0]),
        thruster(4, [-0.195, 0.265, 0.1], [C, S, 0.0]),
        thruster(5, [0.15, 0.0, 0.0], [0.0, 0.0, 1.0]),
        thruster(6, [-0.15, 0.0, 0.0], [0.0, 0.0, 1.0]),
    ]
}

/// The pilot's configuration: the field presets (band Table 2, guidance Eq. 26, GSTA of
/// Sec. 6.2), the default global fallback and reference models.
pub fn config() -> PilotConfig {
    PilotConfig {
        band: BandParams::field(),
        guidance: GuidanceParams::field(),
        fallback: Some(FallbackParams::default()),
        controller: ControllerConfig::Gsta(GstaParams::field()),
        velocity_reference: VelocityReferenceParams::default(),
        heading_reference: HeadingReferenceParams::default(),
    }
}

/// What a run gives, small enough to print and compare.
#[derive(Debug, Clone, PartialEq)]
pub struct Digest {
    /// Steps run.
    pub steps: usize,
    /// Waypoints reached over the run (of [`WAYPOINTS`]).
    pub waypoints_reached: usize,
    /// The step at which the pilot reported every waypoint reached, if it did.
    pub done_at: Option<usize>,
    /// `Σ τ` over the run, per axis `[X, Y, Z, N]` (N, N·m).
    pub tau_sum: [f64; 4],
    /// The final `η = [x, y, z, ψ]` of the kinematic vehicle (m, rad).
    pub final_eta: [f64; 4],
    /// The smallest distance from the vehicle's centre to the surface of O1 and O2 (m).
    pub min_clearance: [f64; 2],
    /// FNV-1a (64 bit) over the bits of every step's τ and η: equal hashes are bit-equal runs.
    pub hash: u64,
}

impl Digest {
    /// The printout compared between the firmware and the host: one `key=value` a line,
    /// floats in Rust's shortest round-trip form (so equal text is equal bits).
    pub fn lines(&self) -> Vec<String> {
        let f4 = |v: &[f64; 4]| format!("{:?},{:?},{:?},{:?}", v[0], v[1], v[2], v[3]);
        vec![
            format!("steps={}", self.steps),
            format!(
                "waypoints_reached={}/{}",
                self.waypoints_reached,
                WAYPOINTS.len()
            ),
            match self.done_at {
                Some(k) => format!("done_at={k}"),
                None => String::from("done_at=none"),
            },
            format!("tau_sum={}", f4(&self.tau_sum)),
            format!("final_eta={}", f4(&self.final_eta)),
            format!(
                "min_clearance={:?},{:?}",
                self.min_clearance[0], self.min_clearance[1]
            ),
            format!("hash={:016x}", self.hash),
        ]
    }
}

const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
const FNV_PRIME: u64 = 0x0000_0100_0000_01b3;

fn fnv(hash: u64, x: f64) -> u64 {
    x.to_bits()
        .to_le_bytes()
        .iter()
        .fold(hash, |h, &b| (h ^ u64::from(b)).wrapping_mul(FNV_PRIME))
}

/// The recorded input sequence: the first 300 GNC steps of the simulator's run of
/// `worlds/field-virtual-obstacles.toml`, the true `η` and `ν` of each (CSV: `t_s, x, y, z,
/// ψ, u, v, w, r`; `#` lines are comments).
pub const RECORDED_NAV_CSV: &str = include_str!("../data/field-virtual-obstacles-300.csv");

/// Why a recorded input sequence could not be read.
#[derive(Debug, Clone, PartialEq)]
pub enum ReplayError {
    /// Line `line` (1-based) is not nine numbers.
    BadLine {
        /// The line number.
        line: usize,
    },
    /// The pilot could not be built.
    Pilot(PilotError),
}

impl core::fmt::Display for ReplayError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            ReplayError::BadLine { line } => {
                write!(f, "recorded input line {line}: expected 9 numbers")
            }
            ReplayError::Pilot(e) => write!(f, "{e}"),
        }
    }
}

/// The navigation states of a recorded CSV (see [`RECORDED_NAV_CSV`]).
pub fn parse_recording(csv: &str) -> Result<Vec<NavState>, ReplayError> {
    let mut states = Vec::new();
    for (i, line) in csv.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') || line.starts_with("t_s") {
            continue;
        }
        let mut v = [0.0; 9];
        let mut n = 0;
        for field in line.split(',') {
            let x: f64 = field
                .trim()
                .parse()
                .map_err(|_| ReplayError::BadLine { line: i + 1 })?;
            *v.get_mut(n).ok_or(ReplayError::BadLine { line: i + 1 })? = x;
            n += 1;
        }
        if n != 9 {
            return Err(ReplayError::BadLine { line: i + 1 });
        }
        states.push(NavState {
            eta: Vector4::new(v[1], v[2], v[3], v[4]),
            nu: Vector4::new(v[5], v[6], v[7], v[8]),
        });
    }
    Ok(states)
}

/// What a replay gives: the pilot's outputs over a recorded input sequence, open loop.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayDigest {
    /// Waypoints reached.
    pub waypoints_reached: usize,
    /// Every step's `[X, Y, Z, N]` of τ (N, N·m), world-frame velocity setpoint (m/s, NED)
    /// and heading setpoint (rad).
    pub outputs: Vec<[f64; 8]>,
}

impl ReplayDigest {
    /// The printout compared between the firmware and the host: `replay_steps`,
    /// `replay_waypoints_reached`, and one `replay_step=k:` line of the eight outputs a step.
    ///
    /// Unlike the closed-loop [`Digest`], these are compared to a tolerance (1e-9):
    /// measured, 23 of the 2400 values differ in the last bit between the Cortex-M7 and the
    /// host (at most 1.4e-17), because `sin`, `cos` and `atan2` are glibc's on the host and
    /// the `libm` crate's on the microcontroller. The replay is open loop, so nothing grows.
    pub fn lines(&self) -> Vec<String> {
        let mut lines = vec![
            format!("replay_steps={}", self.outputs.len()),
            format!("replay_waypoints_reached={}", self.waypoints_reached),
        ];
        for (k, o) in self.outputs.iter().enumerate() {
            let mut line = format!("replay_step={k}:");
            for (i, x) in o.iter().enumerate() {
                if i > 0 {
                    line.push(',');
                }
                line.push_str(&format!("{x:?}"));
            }
            lines.push(line);
        }
        lines
    }
}

/// Steps the pilot over recorded navigation states (open loop: the states do not depend on
/// its outputs), with the field case's mission, obstacles and seafloor, calling `each(k,
/// &output)` after step `k`.
pub fn replay(
    states: &[NavState],
    mut each: impl FnMut(usize, &PilotOutput),
) -> Result<ReplayDigest, ReplayError> {
    let model = argus_mini();
    let mut pilot = Pilot::new(config(), &model).map_err(ReplayError::Pilot)?;
    let (obstacles, seafloor) = world();
    let mut digest = ReplayDigest {
        waypoints_reached: 0,
        outputs: Vec::with_capacity(states.len()),
    };
    let Some(first) = states.first() else {
        return Ok(digest);
    };
    pilot
        .set_mission(first.position(), first.eta[3], &mission())
        .map_err(ReplayError::Pilot)?;
    for (k, nav) in states.iter().enumerate() {
        let out = pilot.step(DT_S, nav, &obstacles, &seafloor);
        digest.waypoints_reached += out.plan.waypoints_reached;
        let t = out.control.tau.unwrap_or_else(Vector4::zeros);
        let v = out.plan.velocity_setpoint_world;
        digest
            .outputs
            .push([t[0], t[1], t[2], t[3], v[0], v[1], v[2], out.plan.heading]);
        each(k, &out);
    }
    Ok(digest)
}

fn mission() -> Vec<Vec3> {
    WAYPOINTS
        .iter()
        .map(|w| Vec3::new(w[0], w[1], w[2]))
        .collect()
}

fn world() -> (ObstacleSet, Seafloor) {
    let mut obstacles = ObstacleSet::new();
    for (c, r) in OBSTACLES {
        obstacles.insert(Obstacle::ball(Vec3::new(c[0], c[1], c[2]), r));
    }
    let seafloor = Seafloor::Flat {
        depth: SEAFLOOR_DEPTH_M,
    };
    (obstacles, seafloor)
}

/// Runs the pilot for `steps` GNC steps of [`DT_S`] along the kinematic vehicle, calling
/// `each(k, &output)` after step `k` (the firmware counts instructions around it), and
/// returns the [`Digest`].
///
/// The vehicle takes the reference models' output as its velocity: `ν = [u_d, v_d, w_d,
/// ψ̇_d]`, and `η` advances by `J(ψ) ν Δt` (Eq. 1 in 4 DOF, explicit Euler). The controller
/// still runs on that state (its τ is what the digest sums); the vehicle ignores τ.
pub fn run(steps: usize, mut each: impl FnMut(usize, &PilotOutput)) -> Result<Digest, PilotError> {
    let model = argus_mini();
    let mut pilot = Pilot::new(config(), &model)?;
    let waypoints = mission();
    let mut eta = Vector4::new(START[0], START[1], START[2], START[3]);
    let mut nu = Vector4::zeros();
    pilot.set_mission(Vec3::new(eta[0], eta[1], eta[2]), eta[3], &waypoints)?;
    let (obstacles, seafloor) = world();
    let mut digest = Digest {
        steps,
        waypoints_reached: 0,
        done_at: None,
        tau_sum: [0.0; 4],
        final_eta: [0.0; 4],
        min_clearance: [f64::INFINITY; 2],
        hash: FNV_OFFSET,
    };
    for k in 0..steps {
        let nav = NavState { eta, nu };
        let out = pilot.step(DT_S, &nav, &obstacles, &seafloor);
        digest.waypoints_reached += out.plan.waypoints_reached;
        if digest.done_at.is_none() && matches!(out.plan.status, PilotStatus::Done) {
            digest.done_at = Some(k);
        }
        let tau = out.control.tau.unwrap_or_else(Vector4::zeros);
        for (sum, t) in digest.tau_sum.iter_mut().zip(tau.iter()) {
            *sum += t;
            digest.hash = fnv(digest.hash, *t);
        }
        each(k, &out);

        // The kinematic vehicle: exactly the reference models' velocity and yaw rate.
        let reference = &out.control.reference;
        nu = Vector4::new(
            reference.v_d[0],
            reference.v_d[1],
            reference.v_d[2],
            reference.psi_dot_d,
        );
        let v_world = body_to_world(eta[3], &Vector3::new(nu[0], nu[1], nu[2]));
        eta += Vector4::new(v_world[0], v_world[1], v_world[2], nu[3]) * DT_S;
        for x in eta.iter() {
            digest.hash = fnv(digest.hash, *x);
        }
        for (clearance, (c, r)) in digest.min_clearance.iter_mut().zip(OBSTACLES) {
            let d =
                (Vector3::new(eta[0], eta[1], eta[2]) - Vector3::new(c[0], c[1], c[2])).norm() - r;
            *clearance = clearance.min(d);
        }
    }
    digest.final_eta = [eta[0], eta[1], eta[2], eta[3]];
    Ok(digest)
}
