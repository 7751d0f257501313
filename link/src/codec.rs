//! One UDP datagram ↔ MAVLink frames (`ardupilotmega` dialect).
//!
//! [`encode`] writes one MAVLink 2 frame, signed when given a
//! [`LinkSigning`]. [`decode_datagram`] reads every CRC-valid MAVLink 1 or 2
//! frame of a datagram, checks signatures when given a [`LinkSigning`], and
//! says whether anything in it was not a frame.

use mavlink::dialects::ardupilotmega::MavMessage;
use mavlink::{
    MAVLinkMessageRaw, MAVLinkV2MessageRaw, MavHeader, MavlinkReader, MavlinkVersion, Message,
};

use crate::signing::{LinkSigning, Verdict};

/// A decoded frame.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// Sender and sequence.
    pub header: MavHeader,
    /// The message.
    pub message: MavMessage,
    /// How its signature checked out (`Unsigned` when the link does not sign).
    pub verdict: Verdict,
    /// The payload as received (MAVLink 2 may truncate trailing zeros), for
    /// the extension fields the dialect is built without.
    payload: Vec<u8>,
}

impl Frame {
    /// The `target_system`, `target_component` extension fields of a
    /// `COMMAND_ACK` (payload bytes 8 and 9: `command` u16, `result`,
    /// `progress`, `result_param2` i32, then the two targets). `None` for
    /// other messages, or when the sender left them zero (old firmware).
    pub fn command_ack_target(&self) -> Option<(u8, u8)> {
        if !matches!(self.message, MavMessage::COMMAND_ACK(_)) {
            return None;
        }
        let sys = self.payload.get(8).copied().unwrap_or(0);
        let comp = self.payload.get(9).copied().unwrap_or(0);
        (sys != 0).then_some((sys, comp))
    }

    /// The `mission_type` extension field (`MAV_MISSION_TYPE`) of
    /// `MISSION_COUNT` (payload byte 4) and `MISSION_ITEM_INT` (byte 37);
    /// 0 (`MAV_MISSION_TYPE_MISSION`) when absent. `None` for other messages.
    pub fn mission_type(&self) -> Option<u8> {
        let at = match self.message {
            MavMessage::MISSION_COUNT(_) => 4,
            MavMessage::MISSION_ITEM_INT(_) => 37,
            _ => return None,
        };
        Some(self.payload.get(at).copied().unwrap_or(0))
    }
}

/// What a datagram held.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Decoded {
    /// The frames, in order, with their signature verdicts (a frame whose
    /// signature was checked and failed is still listed, with its verdict).
    pub frames: Vec<Frame>,
    /// The datagram held no frame, or a frame that did not parse.
    pub malformed: bool,
}

/// Encodes `msg` as one MAVLink 2 frame from `header`; signed with `signing`
/// at signing time `now` (see [`crate::signing::timestamp_now`]) if given.
pub fn encode(
    header: MavHeader,
    msg: &MavMessage,
    signing: Option<(&mut LinkSigning, u64)>,
) -> Vec<u8> {
    let mut raw = MAVLinkV2MessageRaw::new();
    match signing {
        Some((s, now)) => {
            raw.serialize_message_for_signing(header, msg);
            s.sign(&mut raw, now);
        }
        None => raw.serialize_message(header, msg),
    }
    raw.raw_bytes().to_vec()
}

/// Decodes every CRC-valid frame of a datagram; with `signing`, checks each
/// frame's signature at signing time `now`.
pub fn decode_datagram(bytes: &[u8], mut signing: Option<(&mut LinkSigning, u64)>) -> Decoded {
    let mut reader = MavlinkReader::new(bytes);
    let mut out = Decoded::default();
    loop {
        let raw = match reader.read_any_raw_message::<MavMessage>() {
            Ok(raw) => raw,
            Err(mavlink::error::MessageReadError::Io(_)) => break,
            Err(_) => {
                out.malformed = true;
                continue;
            }
        };
        let (version, id, header) = match &raw {
            MAVLinkMessageRaw::V1(r) => (
                MavlinkVersion::V1,
                u32::from(r.message_id()),
                MavHeader {
                    system_id: r.system_id().into(),
                    component_id: r.component_id(),
                    sequence: r.sequence(),
                },
            ),
            MAVLinkMessageRaw::V2(r) => (
                MavlinkVersion::V2,
                r.message_id(),
                MavHeader {
                    system_id: r.system_id(),
                    component_id: r.component_id(),
                    sequence: r.sequence(),
                },
            ),
        };
        let payload = raw.payload();
        let Ok(message) = MavMessage::parse(version, id, payload) else {
            out.malformed = true;
            continue;
        };
        let verdict = match signing.as_mut() {
            Some((s, now)) => s.verify(&raw, *now),
            None => Verdict::Unsigned,
        };
        out.frames.push(Frame {
            header,
            message,
            verdict,
            payload: payload.to_vec(),
        });
    }
    if out.frames.is_empty() {
        out.malformed = true;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signing::{SigningConfig, SigningKey};
    use mavlink::dialects::ardupilotmega::{
        COMMAND_ACK_DATA, HEARTBEAT_DATA, MISSION_COUNT_DATA, MavCmd, MavResult,
    };

    fn heartbeat() -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA::default())
    }

    fn header(sys: u8, seq: u8) -> MavHeader {
        MavHeader {
            system_id: sys.into(),
            component_id: 1,
            sequence: seq,
        }
    }

    #[test]
    fn round_trip_and_garbage() {
        let bytes = encode(header(1, 7), &heartbeat(), None);
        let d = decode_datagram(&bytes, None);
        assert!(!d.malformed);
        assert_eq!(d.frames.len(), 1);
        assert_eq!(d.frames[0].header, header(1, 7));
        assert_eq!(d.frames[0].message, heartbeat());
        assert!(decode_datagram(b"hello, vehicle", None).malformed);
        // A frame with a corrupted CRC is not a frame.
        let mut corrupt = bytes.clone();
        let last = corrupt.len() - 1;
        corrupt[last] ^= 0xff;
        let d = decode_datagram(&corrupt, None);
        assert!(d.malformed && d.frames.is_empty());
        // Two frames in one datagram.
        let mut two = bytes.clone();
        two.extend(encode(header(2, 8), &heartbeat(), None));
        assert_eq!(decode_datagram(&two, None).frames.len(), 2);
        // The same message as the mavlink crate writes it.
        let mut theirs = Vec::new();
        mavlink::write_v2_msg(&mut theirs, header(1, 7), &heartbeat()).unwrap();
        assert_eq!(theirs, bytes);
    }

    #[test]
    fn signed_frames_round_trip() {
        let cfg = SigningConfig {
            key: SigningKey::from_passphrase("seaband"),
            link_id: 2,
            require_signed: true,
        };
        let mut tx = LinkSigning::new(cfg.clone());
        let mut rx = LinkSigning::new(cfg);
        let now = 300_000_000_000;
        let bytes = encode(header(1, 0), &heartbeat(), Some((&mut tx, now)));
        assert_eq!(bytes[2] & 1, 1, "the signed flag");
        let d = decode_datagram(&bytes, Some((&mut rx, now)));
        assert_eq!(d.frames[0].verdict, Verdict::Signed);
        assert_eq!(d.frames[0].message, heartbeat());
        let d = decode_datagram(&bytes, Some((&mut rx, now)));
        assert_eq!(d.frames[0].verdict, Verdict::Replayed);
        let plain = encode(header(1, 0), &heartbeat(), None);
        let d = decode_datagram(&plain, Some((&mut rx, now)));
        assert_eq!(d.frames[0].verdict, Verdict::Unsigned);
    }

    #[test]
    fn extension_fields_are_read_from_the_payload() {
        // A COMMAND_ACK with its MAVLink 2 target extension, as ArduPilot sends it:
        // command 400 (LE), result 2, progress 0, result_param2 0, target 255/196.
        let mut raw = MAVLinkV2MessageRaw::new();
        raw.serialize_message(
            header(1, 0),
            &MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
                command: MavCmd::MAV_CMD_COMPONENT_ARM_DISARM,
                result: MavResult::MAV_RESULT_DENIED,
            }),
        );
        let base = raw.raw_bytes().to_vec();
        assert_eq!(base[1], 3, "payload length without extensions");
        // Rebuild the frame with a 10-byte payload: the crate's own checksum.
        let mut payload = base[10..13].to_vec();
        payload.extend([0, 0, 0, 0, 0, 255, 196]);
        let frame = frame_with_payload(1, 77, &payload);
        let d = decode_datagram(&frame, None);
        assert!(!d.malformed, "{d:?}");
        assert_eq!(d.frames[0].command_ack_target(), Some((255, 196)));
        // Without the extension: unknown target.
        let d = decode_datagram(&base, None);
        assert_eq!(d.frames[0].command_ack_target(), None);
        // MISSION_COUNT with mission_type = 1 (fence).
        let frame = frame_with_payload(1, 44, &[3, 0, 1, 1, 1]);
        let d = decode_datagram(&frame, None);
        assert!(matches!(
            d.frames[0].message,
            MavMessage::MISSION_COUNT(MISSION_COUNT_DATA { count: 3, .. })
        ));
        assert_eq!(d.frames[0].mission_type(), Some(1));
        assert_eq!(d.frames[0].command_ack_target(), None);
    }

    /// A MAVLink 2 frame with an arbitrary payload (CRC over header and payload
    /// with the message's CRC_EXTRA).
    fn frame_with_payload(sys: u8, id: u32, payload: &[u8]) -> Vec<u8> {
        let crc_extra = MavMessage::extra_crc(id);
        let mut f = vec![0xfd, payload.len() as u8, 0, 0, 0, sys, 1];
        f.extend(&id.to_le_bytes()[..3]);
        f.extend(payload);
        let crc = mavlink::calculate_crc(&f[1..], crc_extra);
        f.extend(crc.to_le_bytes());
        f
    }
}
