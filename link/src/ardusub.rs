//! ArduSub's vocabulary on the wire: its flight modes (the `custom_mode` of its
//! `HEARTBEAT`) and the armed flag.
//!
//! The numbers are ArduSub's `Mode::Number` (`ArduSub/mode.h` in ArduPilot).
//! ArduSub reports its mode in every `HEARTBEAT` as `custom_mode`, with
//! `MAV_MODE_FLAG_CUSTOM_MODE_ENABLED` set in `base_mode`, and its armed state
//! as `MAV_MODE_FLAG_SAFETY_ARMED` in `base_mode`; the other `base_mode` bits
//! are derived from the mode and carry nothing more. QGroundControl names
//! `ALT_HOLD` "Depth Hold".

/// `MAV_MODE_FLAG_SAFETY_ARMED` in `HEARTBEAT.base_mode`.
pub const BASE_MODE_ARMED: u8 = 0b1000_0000;

/// An ArduSub flight mode (`HEARTBEAT.custom_mode`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SubMode {
    /// 0: manual angle, manual depth (pilot throttle).
    Stabilize,
    /// 1: body-frame rate control, manual depth.
    Acro,
    /// 2: stabilize with automatic depth hold at neutral throttle ("Depth Hold").
    AltHold,
    /// 3: runs the mission stored on the autopilot.
    Auto,
    /// 4: follows position / velocity targets from a GCS or companion
    /// (`SET_POSITION_TARGET_LOCAL_NED`).
    Guided,
    /// 7: circles a point.
    Circle,
    /// 9: returns to the surface, pilot keeps horizontal control.
    Surface,
    /// 16: holds position with pilot overrides.
    PosHold,
    /// 19: pilot input straight to the thrusters, no stabilisation.
    Manual,
    /// 20: detects the motors' directions.
    MotorDetect,
    /// 21: holds the distance to the seafloor (range finder).
    SurfTrak,
}

impl SubMode {
    /// Every mode, in `custom_mode` order.
    pub const ALL: [SubMode; 11] = [
        Self::Stabilize,
        Self::Acro,
        Self::AltHold,
        Self::Auto,
        Self::Guided,
        Self::Circle,
        Self::Surface,
        Self::PosHold,
        Self::Manual,
        Self::MotorDetect,
        Self::SurfTrak,
    ];

    /// ArduSub's `custom_mode` number.
    pub const fn custom_mode(self) -> u32 {
        match self {
            Self::Stabilize => 0,
            Self::Acro => 1,
            Self::AltHold => 2,
            Self::Auto => 3,
            Self::Guided => 4,
            Self::Circle => 7,
            Self::Surface => 9,
            Self::PosHold => 16,
            Self::Manual => 19,
            Self::MotorDetect => 20,
            Self::SurfTrak => 21,
        }
    }

    /// The mode with this `custom_mode` number, if ArduSub has one.
    pub fn from_custom_mode(n: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.custom_mode() == n)
    }

    /// ArduSub's name of the mode (as in its `AVAILABLE_MODES`).
    pub const fn name(self) -> &'static str {
        match self {
            Self::Stabilize => "STABILIZE",
            Self::Acro => "ACRO",
            Self::AltHold => "ALT_HOLD",
            Self::Auto => "AUTO",
            Self::Guided => "GUIDED",
            Self::Circle => "CIRCLE",
            Self::Surface => "SURFACE",
            Self::PosHold => "POSHOLD",
            Self::Manual => "MANUAL",
            Self::MotorDetect => "MOTORDETECT",
            Self::SurfTrak => "SURFTRAK",
        }
    }
}

impl std::fmt::Display for SubMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// The name of a `custom_mode` number: ArduSub's, or `MODE(n)` for one it does not have.
pub fn mode_name(custom_mode: u32) -> String {
    match SubMode::from_custom_mode(custom_mode) {
        Some(m) => m.name().to_owned(),
        None => format!("MODE({custom_mode})"),
    }
}

/// The armed flag of a `HEARTBEAT.base_mode`.
pub const fn is_armed(base_mode: u8) -> bool {
    base_mode & BASE_MODE_ARMED != 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_names_are_ardusubs() {
        let table: Vec<_> = SubMode::ALL
            .iter()
            .map(|m| (m.custom_mode(), m.name()))
            .collect();
        assert_eq!(
            table,
            [
                (0, "STABILIZE"),
                (1, "ACRO"),
                (2, "ALT_HOLD"),
                (3, "AUTO"),
                (4, "GUIDED"),
                (7, "CIRCLE"),
                (9, "SURFACE"),
                (16, "POSHOLD"),
                (19, "MANUAL"),
                (20, "MOTORDETECT"),
                (21, "SURFTRAK"),
            ]
        );
        for m in SubMode::ALL {
            assert_eq!(SubMode::from_custom_mode(m.custom_mode()), Some(m));
        }
        assert_eq!(SubMode::from_custom_mode(5), None);
        assert_eq!(mode_name(19), "MANUAL");
        assert_eq!(mode_name(30), "MODE(30)");
        assert!(is_armed(0b1000_0001));
        assert!(!is_armed(0b0101_0001));
        assert_eq!(
            u32::from(BASE_MODE_ARMED),
            mavlink::dialects::ardupilotmega::MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED.bits() as u32
        );
    }
}
