//! The MAVLink messages the driver sends, built in one place.
//!
//! ArduSub conventions (GUIDED mode, <https://www.ardusub.com/developers/pymavlink.html>
//! and the MAVLink common set):
//!
//! * `SET_POSITION_TARGET_LOCAL_NED` in `MAV_FRAME_LOCAL_NED` with
//!   [`VELOCITY_YAW_TYPE_MASK`] (position, acceleration and yaw rate ignored):
//!   ArduSub tracks `vx, vy, vz` (m/s, NED) and `yaw` (rad).
//! * `MANUAL_CONTROL`: `x` forward, `y` right, `r` yaw (clockwise) in
//!   `[-1000, 1000]`, and `z` throttle in `[0, 1000]` with 500 neutral and 1000
//!   full *up* (ArduSub's joystick convention).
//! * `COMMAND_LONG` `MAV_CMD_DO_SET_MODE` (176) with
//!   `param1 = MAV_MODE_FLAG_CUSTOM_MODE_ENABLED`, `param2 = custom_mode`, and
//!   `MAV_CMD_COMPONENT_ARM_DISARM` (400) with `param1 = 1`.
//! * `COMMAND_LONG` `MAV_CMD_SET_MESSAGE_INTERVAL` (511) with `param1` the
//!   message id and `param2` the interval (µs), and `REQUEST_DATA_STREAM` (the
//!   older stream-group request), see [`crate::streams`].
//! * A GCS `HEARTBEAT`: `MAV_TYPE_GCS`, `MAV_AUTOPILOT_INVALID`.

#[allow(deprecated)]
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, HEARTBEAT_DATA, MANUAL_CONTROL_DATA, MISSION_ACK_DATA,
    MISSION_REQUEST_INT_DATA, MavAutopilot, MavCmd, MavDataStream, MavFrame, MavMessage,
    MavMissionResult, MavModeFlag, MavState, MavType, PositionTargetTypemask,
    REQUEST_DATA_STREAM_DATA, SET_POSITION_TARGET_LOCAL_NED_DATA,
};

use crate::mission::MissionError;

/// Ignore position (bits 0–2), acceleration (bits 6–8) and yaw rate (bit 11):
/// `0b1001_1100_0111` = 2503. Velocity and yaw are used.
pub const VELOCITY_YAW_TYPE_MASK: u16 = 0b1001_1100_0111;

/// Our GCS heartbeat.
pub fn gcs_heartbeat() -> MavMessage {
    MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0,
        mavtype: MavType::MAV_TYPE_GCS,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::empty(),
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    })
}

/// Velocity + yaw setpoint (m/s NED, rad). `time_boot_ms` echoes the vehicle
/// time of the state it answers (the SIL lock-step uses it).
pub fn velocity_setpoint(
    target: (u8, u8),
    time_boot_ms: u32,
    velocity_ned: [f64; 3],
    yaw: f64,
) -> MavMessage {
    MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
        time_boot_ms,
        target_system: target.0,
        target_component: target.1,
        coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
        type_mask: PositionTargetTypemask::from_bits_truncate(VELOCITY_YAW_TYPE_MASK),
        vx: velocity_ned[0] as f32,
        vy: velocity_ned[1] as f32,
        vz: velocity_ned[2] as f32,
        yaw: yaw as f32,
        ..Default::default()
    })
}

/// Maps a body force `τ = [X, Y, Z, N]` (N, N·m, FRD) to `MANUAL_CONTROL`, with
/// `full_scale` the force of a full stick deflection per axis. Saturates.
pub fn manual_control(target_system: u8, tau: [f64; 4], full_scale: [f64; 4]) -> MavMessage {
    let frac = |i: usize| {
        let f = tau[i] / full_scale[i];
        if f.is_finite() {
            f.clamp(-1.0, 1.0)
        } else {
            0.0
        }
    };
    MavMessage::MANUAL_CONTROL(MANUAL_CONTROL_DATA {
        target: target_system,
        x: (frac(0) * 1000.0).round() as i16,
        y: (frac(1) * 1000.0).round() as i16,
        // FRD: positive Z is down; ArduSub's throttle is 1000 = full up.
        z: (500.0 - frac(2) * 500.0).round() as i16,
        r: (frac(3) * 1000.0).round() as i16,
        buttons: 0,
    })
}

/// Inverse of [`manual_control`] (used by the simulator's SIL side and tests).
pub fn manual_control_to_tau(m: &MANUAL_CONTROL_DATA, full_scale: [f64; 4]) -> [f64; 4] {
    let c = |v: i16, scale: f64| (f64::from(v) / 1000.0).clamp(-1.0, 1.0) * scale;
    [
        c(m.x, full_scale[0]),
        c(m.y, full_scale[1]),
        ((500.0 - f64::from(m.z)) / 500.0).clamp(-1.0, 1.0) * full_scale[2],
        c(m.r, full_scale[3]),
    ]
}

/// `MAV_CMD_DO_SET_MODE` to an ArduSub custom mode.
pub fn set_mode(target: (u8, u8), custom_mode: u32) -> MavMessage {
    MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        target_system: target.0,
        target_component: target.1,
        command: MavCmd::MAV_CMD_DO_SET_MODE,
        param1: f32::from(MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED.bits()),
        param2: custom_mode as f32,
        ..Default::default()
    })
}

/// `MAV_CMD_SET_MESSAGE_INTERVAL`: send message `message_id` every `interval_us` µs.
pub fn set_message_interval(target: (u8, u8), message_id: u32, interval_us: f32) -> MavMessage {
    MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        target_system: target.0,
        target_component: target.1,
        command: MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
        param1: message_id as f32,
        param2: interval_us,
        ..Default::default()
    })
}

/// `REQUEST_DATA_STREAM`: start stream group `group` at `rate_hz` (superseded
/// in MAVLink, kept for old firmware, see [`crate::streams`]).
#[allow(deprecated)]
pub fn request_data_stream(target: (u8, u8), group: MavDataStream, rate_hz: u16) -> MavMessage {
    MavMessage::REQUEST_DATA_STREAM(REQUEST_DATA_STREAM_DATA {
        target_system: target.0,
        target_component: target.1,
        req_stream_id: group,
        req_message_rate: rate_hz,
        start_stop: 1,
    })
}

/// `MAV_CMD_COMPONENT_ARM_DISARM` (arm).
pub fn arm(target: (u8, u8)) -> MavMessage {
    MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        target_system: target.0,
        target_component: target.1,
        command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
        param1: 1.0,
        ..Default::default()
    })
}

/// `MISSION_REQUEST_INT(seq)` to the uploader.
pub fn mission_request(target: (u8, u8), seq: u16) -> MavMessage {
    MavMessage::MISSION_REQUEST_INT(MISSION_REQUEST_INT_DATA {
        seq,
        target_system: target.0,
        target_component: target.1,
    })
}

/// `MISSION_ACK` with `MAV_MISSION_ACCEPTED` (`None`) or the error.
pub fn mission_ack(target: (u8, u8), error: Option<MissionError>) -> MavMessage {
    let mavtype = match error {
        None => MavMissionResult::MAV_MISSION_ACCEPTED,
        Some(MissionError::UnsupportedFrame) => MavMissionResult::MAV_MISSION_UNSUPPORTED_FRAME,
        Some(MissionError::Unsupported) => MavMissionResult::MAV_MISSION_UNSUPPORTED,
        Some(MissionError::InvalidX) => MavMissionResult::MAV_MISSION_INVALID_PARAM5_X,
        Some(MissionError::InvalidY) => MavMissionResult::MAV_MISSION_INVALID_PARAM6_Y,
        Some(MissionError::InvalidZ) => MavMissionResult::MAV_MISSION_INVALID_PARAM7,
        Some(MissionError::NoSpace) => MavMissionResult::MAV_MISSION_NO_SPACE,
        Some(MissionError::TimedOut) => MavMissionResult::MAV_MISSION_OPERATION_CANCELLED,
    };
    MavMessage::MISSION_ACK(MISSION_ACK_DATA {
        target_system: target.0,
        target_component: target.1,
        mavtype,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_mask_ignores_exactly_position_acceleration_and_yaw_rate() {
        let m = PositionTargetTypemask::from_bits_truncate(VELOCITY_YAW_TYPE_MASK);
        use PositionTargetTypemask as P;
        for ignored in [
            P::POSITION_TARGET_TYPEMASK_X_IGNORE,
            P::POSITION_TARGET_TYPEMASK_Y_IGNORE,
            P::POSITION_TARGET_TYPEMASK_Z_IGNORE,
            P::POSITION_TARGET_TYPEMASK_AX_IGNORE,
            P::POSITION_TARGET_TYPEMASK_AY_IGNORE,
            P::POSITION_TARGET_TYPEMASK_AZ_IGNORE,
            P::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE,
        ] {
            assert!(m.contains(ignored));
        }
        for used in [
            P::POSITION_TARGET_TYPEMASK_VX_IGNORE,
            P::POSITION_TARGET_TYPEMASK_VY_IGNORE,
            P::POSITION_TARGET_TYPEMASK_VZ_IGNORE,
            P::POSITION_TARGET_TYPEMASK_YAW_IGNORE,
            P::POSITION_TARGET_TYPEMASK_FORCE_SET,
        ] {
            assert!(!m.intersects(used));
        }
        assert_eq!(VELOCITY_YAW_TYPE_MASK, 2503);
    }

    #[test]
    fn manual_control_scaling_and_inverse() {
        let scale = [100.0, 100.0, 50.0, 20.0];
        let MavMessage::MANUAL_CONTROL(m) = manual_control(1, [50.0, -200.0, -25.0, 5.0], scale)
        else {
            panic!()
        };
        // 50/100 → 500; −200/100 saturates at −1000; Z = −25 N (up) of 50 → throttle 750; 5/20 → 250.
        assert_eq!((m.x, m.y, m.z, m.r), (500, -1000, 750, 250));
        assert_eq!(manual_control_to_tau(&m, scale), [50.0, -100.0, -25.0, 5.0]);
        let MavMessage::MANUAL_CONTROL(n) = manual_control(1, [f64::NAN, 0.0, 0.0, 0.0], scale)
        else {
            panic!()
        };
        assert_eq!((n.x, n.z), (0, 500));
    }
}
