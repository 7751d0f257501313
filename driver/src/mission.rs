//! Receiving waypoints with the MAVLink mission upload protocol.
//!
//! The driver plays the "drone" side of <https://mavlink.io/en/services/mission.html>
//! for `MAV_MISSION_TYPE_MISSION`:
//!
//! ```text
//! peer → MISSION_COUNT(n)            driver → MISSION_REQUEST_INT(0)
//! peer → MISSION_ITEM_INT(0)         driver → MISSION_REQUEST_INT(1)
//! ...                                ...
//! peer → MISSION_ITEM_INT(n-1)       driver → MISSION_ACK(ACCEPTED) and uses the waypoints
//! ```
//!
//! Items must be `MAV_CMD_NAV_WAYPOINT`, in one of these frames:
//!
//! | frame | x, y | z | waypoint (local NED) |
//! |---|---|---|---|
//! | `MAV_FRAME_LOCAL_NED` (1) | north, east in m × 10⁴ | m, down | as given |
//! | `MAV_FRAME_GLOBAL` (0), `MAV_FRAME_GLOBAL_INT` (5) | lat, lon in degree × 10⁷ | altitude above MSL (m, up) | [`LocalFrame::to_local`] with depth `alt₀ − z` |
//! | `MAV_FRAME_GLOBAL_RELATIVE_ALT` (3), `MAV_FRAME_GLOBAL_RELATIVE_ALT_INT` (6) | lat, lon in degree × 10⁷ | altitude above the origin (m, up) | depth `−z` |
//!
//! QGroundControl plans in the relative-altitude frame; global frames need a
//! geodetic origin (`mission.origin`, see [`crate::geodetic`]). Anything else
//! ends the upload with the `MISSION_ACK` result that names the problem and
//! leaves the current mission unchanged:
//!
//! | problem | `MAV_MISSION_RESULT` |
//! |---|---|
//! | `MISSION_COUNT` of 0 or more than [`MAX_ITEMS`] | `NO_SPACE` |
//! | a fence or rally upload (`mission_type` ≠ 0) | `UNSUPPORTED` |
//! | a command other than `NAV_WAYPOINT` | `UNSUPPORTED` |
//! | another frame, or a global frame without an origin | `UNSUPPORTED_FRAME` |
//! | latitude (x) outside ±90°, or north not finite | `INVALID_PARAM5_X` |
//! | longitude (y) outside ±180° | `INVALID_PARAM6_Y` |
//! | a depth that is negative (above the surface) or not finite | `INVALID_PARAM7` |
//! | the uploader stopped answering | `OPERATION_CANCELLED` |
//!
//! A request is repeated after [`RETRY_S`] without an answer, at most
//! [`MAX_RETRIES`] times. An ArduPilot-style "home" item 0 is a waypoint like
//! any other here: leave it out of the upload.

use nalgebra::Vector3;

use crate::geodetic::{GeodeticError, LocalFrame};

/// Seconds before a `MISSION_REQUEST_INT` is repeated.
pub const RETRY_S: f64 = 1.5;
/// Repeats before an upload is abandoned.
pub const MAX_RETRIES: u32 = 5;
/// Largest mission accepted (items).
pub const MAX_ITEMS: u16 = 1000;

/// `MAV_FRAME_LOCAL_NED`.
pub const FRAME_LOCAL_NED: u8 = 1;
/// `MAV_FRAME_GLOBAL` (lat/lon, altitude above MSL).
pub const FRAME_GLOBAL: u8 = 0;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT` (lat/lon, altitude above home).
pub const FRAME_GLOBAL_RELATIVE_ALT: u8 = 3;
/// `MAV_FRAME_GLOBAL_INT` (lat/lon × 10⁷, altitude above MSL).
pub const FRAME_GLOBAL_INT: u8 = 5;
/// `MAV_FRAME_GLOBAL_RELATIVE_ALT_INT` (lat/lon × 10⁷, altitude above home).
pub const FRAME_GLOBAL_RELATIVE_ALT_INT: u8 = 6;
/// `MAV_CMD_NAV_WAYPOINT`.
pub const CMD_NAV_WAYPOINT: u16 = 16;

/// A mission item, as far as the driver reads it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ItemIn {
    /// `seq`.
    pub seq: u16,
    /// `frame` (`MAV_FRAME`).
    pub frame: u8,
    /// `command` (`MAV_CMD`).
    pub command: u16,
    /// `x` (local frames: m × 10⁴; global frames: latitude, degree × 10⁷).
    pub x: i32,
    /// `y` (local frames: m × 10⁴; global frames: longitude, degree × 10⁷).
    pub y: i32,
    /// `z` (m; down in local frames, up in global ones).
    pub z: f32,
}

/// Why an upload failed (mapped to `MAV_MISSION_RESULT`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissionError {
    /// `MAV_MISSION_UNSUPPORTED_FRAME`.
    UnsupportedFrame,
    /// `MAV_MISSION_UNSUPPORTED`: not a `NAV_WAYPOINT`, or not a mission upload.
    Unsupported,
    /// `MAV_MISSION_INVALID_PARAM5_X`: latitude out of range.
    InvalidX,
    /// `MAV_MISSION_INVALID_PARAM6_Y`: longitude out of range.
    InvalidY,
    /// `MAV_MISSION_INVALID_PARAM7`: depth negative (above the surface) or not finite.
    InvalidZ,
    /// `MAV_MISSION_NO_SPACE`: more than [`MAX_ITEMS`] or zero items.
    NoSpace,
    /// The peer stopped answering.
    TimedOut,
}

/// What the driver must send or do after an event.
#[derive(Debug, Clone, PartialEq)]
pub enum MissionReply {
    /// Nothing.
    None,
    /// Send `MISSION_REQUEST_INT(seq)` to the uploader.
    Request(u16),
    /// Send `MISSION_ACK(ACCEPTED)`; the new waypoints (m, world NED).
    Accepted(Vec<Vector3<f64>>),
    /// Send `MISSION_ACK(error)`; the upload is over.
    Rejected(MissionError),
}

#[derive(Debug, Clone, PartialEq)]
struct Upload {
    count: u16,
    items: Vec<Vector3<f64>>,
    last_request_s: f64,
    retries: u32,
}

/// The upload state machine.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MissionReceiver {
    upload: Option<Upload>,
    origin: Option<LocalFrame>,
}

/// An item's waypoint in the local NED frame (m), or why it cannot be flown.
pub fn waypoint(item: &ItemIn, origin: Option<&LocalFrame>) -> Result<Vector3<f64>, MissionError> {
    if item.command != CMD_NAV_WAYPOINT {
        return Err(MissionError::Unsupported);
    }
    let z = f64::from(item.z);
    let depth = match item.frame {
        FRAME_LOCAL_NED => z,
        FRAME_GLOBAL | FRAME_GLOBAL_INT => origin.map_or(f64::NAN, LocalFrame::surface_alt_m) - z,
        FRAME_GLOBAL_RELATIVE_ALT | FRAME_GLOBAL_RELATIVE_ALT_INT => -z,
        _ => return Err(MissionError::UnsupportedFrame),
    };
    if item.frame == FRAME_LOCAL_NED {
        if !depth.is_finite() || depth < 0.0 {
            return Err(MissionError::InvalidZ);
        }
        return Ok(Vector3::new(
            f64::from(item.x) * 1e-4,
            f64::from(item.y) * 1e-4,
            depth,
        ));
    }
    let Some(origin) = origin else {
        return Err(MissionError::UnsupportedFrame);
    };
    if !depth.is_finite() || depth < 0.0 {
        return Err(MissionError::InvalidZ);
    }
    let (lat, lon) = (f64::from(item.x) * 1e-7, f64::from(item.y) * 1e-7);
    origin.to_local(lat, lon, depth).map_err(|e| match e {
        GeodeticError::Latitude(_) => MissionError::InvalidX,
        GeodeticError::Longitude(_) => MissionError::InvalidY,
        GeodeticError::Height(_) => MissionError::InvalidZ,
    })
}

impl MissionReceiver {
    /// A receiver that converts global-frame items with `origin` (`None`:
    /// they are refused).
    pub fn new(origin: Option<LocalFrame>) -> Self {
        Self {
            upload: None,
            origin,
        }
    }

    /// An upload is in progress.
    pub fn busy(&self) -> bool {
        self.upload.is_some()
    }

    /// `MISSION_COUNT(count)` arrived (a new count restarts an upload).
    pub fn on_count(&mut self, now_s: f64, count: u16) -> MissionReply {
        if count == 0 || count > MAX_ITEMS {
            self.upload = None;
            return MissionReply::Rejected(MissionError::NoSpace);
        }
        self.upload = Some(Upload {
            count,
            items: Vec::with_capacity(count.into()),
            last_request_s: now_s,
            retries: 0,
        });
        MissionReply::Request(0)
    }

    /// `MISSION_ITEM_INT` arrived.
    pub fn on_item(&mut self, now_s: f64, item: ItemIn) -> MissionReply {
        let Some(up) = self.upload.as_mut() else {
            return MissionReply::None;
        };
        let expected = up.items.len() as u16;
        if item.seq != expected {
            // A duplicate or out-of-order item: ask again for the one we need.
            up.last_request_s = now_s;
            return MissionReply::Request(expected);
        }
        let w = match waypoint(&item, self.origin.as_ref()) {
            Ok(w) => w,
            Err(e) => {
                self.upload = None;
                return MissionReply::Rejected(e);
            }
        };
        up.items.push(w);
        up.last_request_s = now_s;
        up.retries = 0;
        if up.items.len() == usize::from(up.count) {
            let items = std::mem::take(&mut up.items);
            self.upload = None;
            MissionReply::Accepted(items)
        } else {
            MissionReply::Request(up.items.len() as u16)
        }
    }

    /// Called every cycle: repeats a request that got no answer, or gives up.
    pub fn on_tick(&mut self, now_s: f64) -> MissionReply {
        let Some(up) = self.upload.as_mut() else {
            return MissionReply::None;
        };
        if now_s - up.last_request_s < RETRY_S {
            return MissionReply::None;
        }
        if up.retries >= MAX_RETRIES {
            self.upload = None;
            return MissionReply::Rejected(MissionError::TimedOut);
        }
        up.retries += 1;
        up.last_request_s = now_s;
        MissionReply::Request(up.items.len() as u16)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wp(seq: u16, x: f64, y: f64, z: f32) -> ItemIn {
        ItemIn {
            seq,
            frame: FRAME_LOCAL_NED,
            command: CMD_NAV_WAYPOINT,
            x: (x * 1e4) as i32,
            y: (y * 1e4) as i32,
            z,
        }
    }

    #[test]
    fn a_two_item_upload() {
        let mut m = MissionReceiver::default();
        assert_eq!(m.on_count(0.0, 2), MissionReply::Request(0));
        assert_eq!(
            m.on_item(0.1, wp(0, 8.0, 15.0, 3.0)),
            MissionReply::Request(1)
        );
        // A duplicate of item 0 is answered with the request for 1 again.
        assert_eq!(
            m.on_item(0.2, wp(0, 8.0, 15.0, 3.0)),
            MissionReply::Request(1)
        );
        let MissionReply::Accepted(w) = m.on_item(0.3, wp(1, 8.0, 22.0, 3.0)) else {
            panic!()
        };
        assert_eq!(
            w,
            vec![Vector3::new(8.0, 15.0, 3.0), Vector3::new(8.0, 22.0, 3.0)]
        );
        assert!(!m.busy());
        assert_eq!(m.on_item(0.4, wp(2, 0.0, 0.0, 1.0)), MissionReply::None);
    }

    #[test]
    fn bad_items_are_rejected() {
        let mut m = MissionReceiver::default();
        assert_eq!(
            m.on_count(0.0, 0),
            MissionReply::Rejected(MissionError::NoSpace)
        );
        m.on_count(0.0, 1);
        // A global frame without an origin.
        let global = ItemIn {
            frame: FRAME_GLOBAL_RELATIVE_ALT_INT,
            ..wp(0, 1.0, 1.0, 1.0)
        };
        assert_eq!(
            m.on_item(0.1, global),
            MissionReply::Rejected(MissionError::UnsupportedFrame)
        );
        m.on_count(0.0, 1);
        let body = ItemIn {
            frame: 8, // MAV_FRAME_BODY_NED
            ..wp(0, 1.0, 1.0, 1.0)
        };
        assert_eq!(
            m.on_item(0.1, body),
            MissionReply::Rejected(MissionError::UnsupportedFrame)
        );
        m.on_count(0.0, 1);
        assert_eq!(
            m.on_item(0.1, wp(0, 1.0, 1.0, -2.0)),
            MissionReply::Rejected(MissionError::InvalidZ)
        );
        m.on_count(0.0, 1);
        let takeoff = ItemIn {
            command: 22,
            ..wp(0, 1.0, 1.0, 1.0)
        };
        assert_eq!(
            m.on_item(0.1, takeoff),
            MissionReply::Rejected(MissionError::Unsupported)
        );
    }

    #[test]
    fn global_frames_with_an_origin() {
        let origin = LocalFrame::new(63.44, 10.40, 0.0).unwrap();
        let mut m = MissionReceiver::new(Some(origin));
        let at = |frame: u8, dlat: i32, dlon: i32, z: f32| ItemIn {
            seq: 0,
            frame,
            command: CMD_NAV_WAYPOINT,
            x: 634_400_000 + dlat,
            y: 104_000_000 + dlon,
            z,
        };
        // Relative altitude −3 m (QGroundControl's frame): 3 m deep.
        let expect = origin.to_local(63.4401, 10.4002, 3.0).unwrap();
        for frame in [FRAME_GLOBAL_RELATIVE_ALT_INT, FRAME_GLOBAL_RELATIVE_ALT] {
            m.on_count(0.0, 1);
            let MissionReply::Accepted(w) = m.on_item(0.1, at(frame, 1_000, 2_000, -3.0)) else {
                panic!()
            };
            assert!((w[0] - expect).norm() < 1e-9, "{} vs {expect}", w[0]);
            assert!(w[0].x > 11.0 && w[0].x < 11.2 && w[0].y > 9.9 && w[0].y < 10.0);
        }
        // Above MSL with the surface at 0: −3 m is 3 m deep.
        m.on_count(0.0, 1);
        let MissionReply::Accepted(w) = m.on_item(0.1, at(FRAME_GLOBAL_INT, 1_000, 2_000, -3.0))
        else {
            panic!()
        };
        assert!((w[0] - expect).norm() < 1e-9);
        // Refusals with the right result.
        for (item, e) in [
            (at(FRAME_GLOBAL_INT, 0, 0, 2.0), MissionError::InvalidZ),
            (
                at(FRAME_GLOBAL_INT, 300_000_000, 0, -1.0),
                MissionError::InvalidX,
            ),
            (
                at(FRAME_GLOBAL_INT, 0, 1_800_000_000, -1.0),
                MissionError::InvalidY,
            ),
            (at(10, 0, 0, -1.0), MissionError::UnsupportedFrame), // GLOBAL_TERRAIN_ALT
        ] {
            m.on_count(0.0, 1);
            assert_eq!(m.on_item(0.1, item), MissionReply::Rejected(e), "{item:?}");
        }
    }

    #[test]
    fn silence_is_retried_then_abandoned() {
        let mut m = MissionReceiver::default();
        m.on_count(0.0, 3);
        assert_eq!(m.on_tick(1.0), MissionReply::None);
        let mut t = 0.0;
        for _ in 0..MAX_RETRIES {
            t += RETRY_S;
            assert_eq!(m.on_tick(t), MissionReply::Request(0));
        }
        t += RETRY_S;
        assert_eq!(m.on_tick(t), MissionReply::Rejected(MissionError::TimedOut));
        assert!(!m.busy());
    }
}
