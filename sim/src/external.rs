//! Commands from outside the simulator: software-in-the-loop.
//!
//! When a run has an [`ExternalCommand`] (e.g. the MAVLink link of `seaband run
//! --mavlink`), the simulator does not run its own planner and guidance: at
//! each GNC step it hands the vehicle's navigation state out (the estimate in
//! worlds with an estimator, as ArduSub publishes its EKF's; the truth
//! otherwise) and takes back whatever
//! setpoint the external program (the real `seaband-driver`) last sent. A
//! velocity setpoint is tracked by the simulated vehicle's own low-level
//! controller (as ArduSub's GUIDED mode would); a force setpoint is applied
//! directly (as the lab trials' `MANUAL_CONTROL` path did).

/// The simulated vehicle's state handed to the outside world.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ExternalState {
    /// Simulated time (s).
    pub time_s: f64,
    /// Position `[x, y, z]` (m, world NED).
    pub position: [f64; 3],
    /// Heading ψ (rad).
    pub heading: f64,
    /// Body velocity `[u, v, w]` (m/s, FRD).
    pub velocity_body: [f64; 3],
    /// Yaw rate r (rad/s).
    pub yaw_rate: f64,
}

/// What the outside world asks the simulated vehicle to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ExternalSetpoint {
    /// Track a world-frame velocity (m/s, NED) and a heading (rad).
    Velocity {
        /// Desired velocity in the world NED frame (m/s).
        velocity_world: [f64; 3],
        /// Desired heading (rad).
        heading: f64,
    },
    /// Apply a generalised force `[X, Y, Z, N]` (N, N·m) directly.
    Force {
        /// Generalised force in the body frame.
        tau: [f64; 4],
    },
    /// Hold: zero velocity at the current heading.
    Hold,
}

/// A source of setpoints outside the simulator.
pub trait ExternalCommand {
    /// Called at each GNC step with the navigation state; returns the setpoint to
    /// apply until the next step, or `None` if nothing has arrived yet (the
    /// simulator then holds).
    fn exchange(&mut self, state: &ExternalState) -> Option<ExternalSetpoint>;

    /// Whether the outside program is still steering: a run whose mission is done keeps
    /// going (up to the world's duration) while this holds. Default: no.
    fn still_steering(&self) -> bool {
        false
    }
}
