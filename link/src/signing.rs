//! MAVLink 2 message signing (<https://mavlink.io/en/guide/message_signing.html>).
//!
//! A signed frame carries 13 more bytes: the sender's **link id** (1 byte), a
//! **timestamp** (6 bytes, little endian, in 10 µs units since
//! 2015-01-01 00:00 UTC) and the **signature**: the first 6 bytes of
//! `SHA-256(key ‖ 0xFD ‖ header ‖ payload ‖ CRC ‖ link id ‖ timestamp)`, with the
//! 32-byte shared secret `key`. The hash is the `mavlink` crate's
//! (`MAVLinkV2MessageRaw::calculate_signature`, feature `mav2-message-signing`,
//! on the `sha2` crate); this module holds the rules around it, in
//! [`LinkSigning`]:
//!
//! * **Sending**: every frame gets our link id and a timestamp of
//!   `max(now, last + 1)`, where `last` is the largest timestamp sent or
//!   accepted on this link — so timestamps strictly increase even in bursts
//!   faster than 10 µs and never fall behind what the peer has seen.
//! * **Receiving**: a frame is accepted only if its signature matches, and
//!   then only if its timestamp is newer than the last one accepted from the
//!   same **stream** — the triple (link id, system id, component id) — or, for
//!   a stream not seen before, no more than one minute (6 000 000 units)
//!   behind our own timestamp `max(now, last)`. An accepted timestamp becomes
//!   the stream's, and raises `last`.
//! * Unsigned frames (and MAVLink 1 frames, which cannot be signed) are
//!   rejected when signing is required; otherwise they pass unchecked. A frame
//!   that claims a signature never passes without a valid one.
//!
//! The signature is checked before the timestamp, so a forged frame cannot
//! move a stream's timestamp forward and lock the real sender out.
//!
//! The key is read from a file ([`SigningKey::load`]) in one of three
//! [`KeyFormat`]s: 64 hex digits, 32 raw bytes, or a passphrase hashed with
//! SHA-256 as MAVProxy's `signing setup` does.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use mavlink::{MAVLinkMessageRaw, MAVLinkV2MessageRaw};
use sha2::{Digest, Sha256};

/// Bytes in a signing key.
pub const KEY_LEN: usize = 32;
/// The MAVLink signing epoch, 2015-01-01 00:00:00 UTC, in Unix seconds.
pub const EPOCH_2015_UNIX_S: u64 = 1_420_070_400;
/// One minute in timestamp units (10 µs): how far behind our own timestamp a
/// new stream's first timestamp may be.
pub const NEW_STREAM_WINDOW: u64 = 6_000_000;
/// The largest 48-bit timestamp.
pub const TIMESTAMP_MAX: u64 = (1 << 48) - 1;
/// `MAVLINK_IFLAG_SIGNED` in the incompatibility flags.
const IFLAG_SIGNED: u8 = 0x01;

/// The wall clock as a signing timestamp: 10 µs units since 2015-01-01 UTC
/// (0 if the clock is before that).
pub fn timestamp_now() -> u64 {
    let micros = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .map_or(0, |d| d.as_micros());
    let since = micros.saturating_sub(u128::from(EPOCH_2015_UNIX_S) * 1_000_000) / 10;
    u64::try_from(since).unwrap_or(u64::MAX).min(TIMESTAMP_MAX)
}

/// How a key file is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum KeyFormat {
    /// 64 hexadecimal digits (upper or lower case); whitespace before, after
    /// and between the digits is ignored. The default.
    #[default]
    Hex,
    /// Exactly 32 bytes, the key itself (as ArduPilot stores it).
    Raw,
    /// A passphrase on the first line (printable ASCII, one trailing `\n` or
    /// `\r\n` dropped); the key is its SHA-256 — MAVProxy's `signing setup
    /// PASSPHRASE` convention.
    Passphrase,
}

/// Errors of reading a signing key.
#[derive(Debug, thiserror::Error)]
pub enum KeyError {
    /// The file could not be read.
    #[error("{path}: cannot read the signing key: {source}")]
    Io {
        /// The key file.
        path: PathBuf,
        /// The error.
        source: std::io::Error,
    },
    /// A hex key that is not 64 hex digits.
    #[error("{path}: expected 64 hex digits (a 32-byte key), found {found}")]
    Hex {
        /// The key file.
        path: PathBuf,
        /// What was found instead.
        found: String,
    },
    /// A raw key of the wrong length.
    #[error("{path}: a raw key is exactly 32 bytes, the file has {len}")]
    RawLength {
        /// The key file.
        path: PathBuf,
        /// The file's length.
        len: usize,
    },
    /// An empty passphrase or one with non-ASCII / control characters.
    #[error("{path}: the passphrase must be one non-empty line of printable ASCII")]
    Passphrase {
        /// The key file.
        path: PathBuf,
    },
    /// All zeros: MAVLink's `SETUP_SIGNING` uses that to mean "signing off".
    #[error("{path}: the key is all zeros (that means \"no signing\" in MAVLink)")]
    Zero {
        /// The key file.
        path: PathBuf,
    },
}

/// A 32-byte MAVLink signing key. Its `Debug` does not show the key.
#[derive(Clone, PartialEq, Eq)]
pub struct SigningKey([u8; KEY_LEN]);

impl std::fmt::Debug for SigningKey {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("SigningKey(..)")
    }
}

impl SigningKey {
    /// The key with these bytes; `None` for all zeros.
    pub fn from_bytes(bytes: [u8; KEY_LEN]) -> Option<Self> {
        bytes.iter().any(|b| *b != 0).then_some(Self(bytes))
    }

    /// SHA-256 of `passphrase` (MAVProxy's `signing setup` convention).
    pub fn from_passphrase(passphrase: &str) -> Self {
        Self(Sha256::digest(passphrase.as_bytes()).into())
    }

    /// Reads the key file at `path` in `format`.
    pub fn load(path: &Path, format: KeyFormat) -> Result<Self, KeyError> {
        let bytes = std::fs::read(path).map_err(|source| KeyError::Io {
            path: path.to_owned(),
            source,
        })?;
        Self::parse(&bytes, format, path)
    }

    /// Parses the contents of a key file (`path` names it in errors).
    pub fn parse(bytes: &[u8], format: KeyFormat, path: &Path) -> Result<Self, KeyError> {
        let path_buf = || path.to_owned();
        let key = match format {
            KeyFormat::Raw => {
                <[u8; KEY_LEN]>::try_from(bytes).map_err(|_| KeyError::RawLength {
                    path: path_buf(),
                    len: bytes.len(),
                })?
            }
            KeyFormat::Hex => {
                let digits: Vec<u8> = bytes
                    .iter()
                    .copied()
                    .filter(|b| !b.is_ascii_whitespace())
                    .collect();
                let found = || {
                    if digits.iter().all(u8::is_ascii_hexdigit) {
                        format!("{} hex digits", digits.len())
                    } else {
                        "characters that are not hex digits".to_owned()
                    }
                };
                if digits.len() != 2 * KEY_LEN || !digits.iter().all(u8::is_ascii_hexdigit) {
                    return Err(KeyError::Hex {
                        path: path_buf(),
                        found: found(),
                    });
                }
                let mut key = [0u8; KEY_LEN];
                for (k, pair) in key.iter_mut().zip(digits.chunks_exact(2)) {
                    // Both are ASCII hex digits (checked above).
                    let hi = (pair[0] as char).to_digit(16).unwrap_or(0);
                    let lo = (pair[1] as char).to_digit(16).unwrap_or(0);
                    *k = (hi * 16 + lo) as u8;
                }
                key
            }
            KeyFormat::Passphrase => {
                let text = bytes
                    .strip_suffix(b"\r\n")
                    .or_else(|| bytes.strip_suffix(b"\n"))
                    .unwrap_or(bytes);
                let ok = !text.is_empty() && text.iter().all(|b| (0x20..0x7f).contains(b));
                let text = std::str::from_utf8(text)
                    .ok()
                    .filter(|_| ok)
                    .ok_or_else(|| KeyError::Passphrase { path: path_buf() })?;
                return Ok(Self::from_passphrase(text));
            }
        };
        Self::from_bytes(key).ok_or_else(|| KeyError::Zero { path: path_buf() })
    }
}

/// How a link signs and what it accepts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SigningConfig {
    /// The shared secret.
    pub key: SigningKey,
    /// Our link id in the frames we sign.
    pub link_id: u8,
    /// Reject unsigned frames (else they pass unchecked; badly signed ones never do).
    pub require_signed: bool,
}

/// The result of checking one received frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// A valid signature with an acceptable timestamp.
    Signed,
    /// No signature (or a MAVLink 1 frame).
    Unsigned,
    /// A signature that does not match the frame and key.
    BadSignature,
    /// A valid signature, but a timestamp not newer than the stream's last one.
    Replayed,
    /// A valid signature on a new stream whose timestamp is more than a minute old.
    StaleStream,
}

/// One link's signing state (see the [module docs](self)).
#[derive(Debug, Clone)]
pub struct LinkSigning {
    cfg: SigningConfig,
    /// Largest timestamp sent or accepted.
    last: u64,
    /// Last accepted timestamp per stream (link id, system id, component id).
    streams: BTreeMap<(u8, u32, u8), u64>,
}

impl LinkSigning {
    /// Fresh state for `cfg`.
    pub fn new(cfg: SigningConfig) -> Self {
        Self {
            cfg,
            last: 0,
            streams: BTreeMap::new(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &SigningConfig {
        &self.cfg
    }

    /// Whether a frame with this verdict is accepted.
    pub fn accepts(&self, v: Verdict) -> bool {
        match v {
            Verdict::Signed => true,
            Verdict::Unsigned => !self.cfg.require_signed,
            Verdict::BadSignature | Verdict::Replayed | Verdict::StaleStream => false,
        }
    }

    /// Signs `raw` (serialised with `serialize_message_for_signing`, so its
    /// signed flag is set) at wall time `now` (signing timestamp units).
    pub fn sign(&mut self, raw: &mut MAVLinkV2MessageRaw, now: u64) {
        let ts = now.max(self.last.saturating_add(1)).min(TIMESTAMP_MAX);
        self.last = ts;
        *raw.signature_link_id_mut() = self.cfg.link_id;
        raw.signature_timestamp_bytes_mut()
            .copy_from_slice(&ts.to_le_bytes()[..6]);
        let mut sig = [0u8; 6];
        raw.calculate_signature(&self.cfg.key.0, &mut sig);
        raw.signature_value_mut().copy_from_slice(&sig);
    }

    /// Checks one received frame at wall time `now` and, if it is validly
    /// signed and fresh, records its timestamp.
    pub fn verify(&mut self, raw: &MAVLinkMessageRaw, now: u64) -> Verdict {
        let MAVLinkMessageRaw::V2(raw) = raw else {
            return Verdict::Unsigned;
        };
        if raw.incompatibility_flags() & IFLAG_SIGNED == 0 {
            return Verdict::Unsigned;
        }
        let mut expected = [0u8; 6];
        raw.calculate_signature(&self.cfg.key.0, &mut expected);
        // Not secret-dependent timing: compare every byte.
        let diff = expected
            .iter()
            .zip(raw.signature_value())
            .fold(0u8, |acc, (a, b)| acc | (a ^ b));
        if diff != 0 {
            return Verdict::BadSignature;
        }
        let ts = raw.signature_timestamp();
        let stream = (raw.signature_link_id(), raw.system_id(), raw.component_id());
        match self.streams.get(&stream) {
            Some(&last) if ts <= last => return Verdict::Replayed,
            Some(_) => {}
            None => {
                let reference = self.last.max(now);
                if ts.saturating_add(NEW_STREAM_WINDOW) < reference {
                    return Verdict::StaleStream;
                }
            }
        }
        self.streams.insert(stream, ts);
        self.last = self.last.max(ts);
        Verdict::Signed
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::MavHeader;
    use mavlink::dialects::ardupilotmega::{HEARTBEAT_DATA, MavMessage};

    fn key(b: u8) -> SigningKey {
        SigningKey::from_bytes([b; KEY_LEN]).unwrap()
    }

    fn signing(b: u8, require: bool) -> LinkSigning {
        LinkSigning::new(SigningConfig {
            key: key(b),
            link_id: 7,
            require_signed: require,
        })
    }

    fn signed_frame(s: &mut LinkSigning, sys: u8, now: u64) -> MAVLinkV2MessageRaw {
        let mut raw = MAVLinkV2MessageRaw::new();
        let h = MavHeader {
            system_id: sys.into(),
            component_id: 1,
            sequence: 0,
        };
        raw.serialize_message_for_signing(h, &MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()));
        s.sign(&mut raw, now);
        raw
    }

    const T0: u64 = 300_000_000_000; // about 2024

    #[test]
    fn wall_clock_is_in_10_us_units_since_2015() {
        let ts = timestamp_now();
        // Between 2025-01-01 (315 532 800 s after the epoch) and 2100.
        assert!(ts > 315_532_800 * 100_000, "{ts}");
        assert!(ts < TIMESTAMP_MAX);
    }

    #[test]
    fn signed_frames_verify_and_carry_link_id_and_increasing_timestamps() {
        let mut tx = signing(3, true);
        let a = signed_frame(&mut tx, 1, T0);
        let b = signed_frame(&mut tx, 1, T0); // same wall time: +1
        let c = signed_frame(&mut tx, 1, T0 - 50); // clock stepped back: still +1
        assert_eq!(a.signature_link_id(), 7);
        assert_eq!(a.signature_timestamp(), T0);
        assert_eq!(b.signature_timestamp(), T0 + 1);
        assert_eq!(c.signature_timestamp(), T0 + 2);
        let mut rx = signing(3, true);
        for f in [&a, &b, &c] {
            assert_eq!(rx.verify(&MAVLinkMessageRaw::V2(*f), T0), Verdict::Signed);
        }
        // The same frame again is a replay; so is an older one.
        assert_eq!(rx.verify(&MAVLinkMessageRaw::V2(c), T0), Verdict::Replayed);
        assert_eq!(rx.verify(&MAVLinkMessageRaw::V2(a), T0), Verdict::Replayed);
        // Another key: bad signature; one flipped payload byte: bad signature.
        let mut other = signing(4, true);
        let forged = signed_frame(&mut other, 1, T0 + 100);
        assert_eq!(
            rx.verify(&MAVLinkMessageRaw::V2(forged), T0),
            Verdict::BadSignature
        );
        let mut bytes = signed_frame(&mut tx, 1, T0 + 100).into_inner();
        bytes[10] ^= 0x01;
        assert_eq!(
            rx.verify(
                &MAVLinkMessageRaw::V2(MAVLinkV2MessageRaw::from_bytes_unparsed(bytes)),
                T0
            ),
            Verdict::BadSignature
        );
    }

    #[test]
    fn new_streams_get_one_minute_and_replays_are_per_stream() {
        let mut rx = signing(3, true);
        let mut old = signing(3, true);
        // 61 s behind our clock: refused; 59 s behind: accepted.
        let stale = signed_frame(&mut old, 1, T0 - 6_100_000);
        assert_eq!(
            rx.verify(&MAVLinkMessageRaw::V2(stale), T0),
            Verdict::StaleStream
        );
        let mut fresh_tx = signing(3, true);
        let fresh = signed_frame(&mut fresh_tx, 1, T0 - 5_900_000);
        assert_eq!(
            rx.verify(&MAVLinkMessageRaw::V2(fresh), T0),
            Verdict::Signed
        );
        // The stream (link 7, system 1, component 1) now exists: its later frames
        // pass whatever their age, earlier ones do not.
        let later = signed_frame(&mut fresh_tx, 1, 0);
        assert_eq!(
            rx.verify(&MAVLinkMessageRaw::V2(later), T0),
            Verdict::Signed
        );
        // Another system is another stream: the same timestamp is not a replay for it.
        let mut tx2 = signing(3, true);
        let other_system = signed_frame(&mut tx2, 2, T0 - 5_900_000);
        assert_eq!(
            rx.verify(&MAVLinkMessageRaw::V2(other_system), T0),
            Verdict::Signed
        );
        // A bad signature never moves a stream forward.
        let mut forger = signing(9, true);
        let forged = signed_frame(&mut forger, 1, TIMESTAMP_MAX - 1);
        assert_eq!(
            rx.verify(&MAVLinkMessageRaw::V2(forged), T0),
            Verdict::BadSignature
        );
        let next = signed_frame(&mut fresh_tx, 1, 0);
        assert_eq!(rx.verify(&MAVLinkMessageRaw::V2(next), T0), Verdict::Signed);
    }

    #[test]
    fn unsigned_frames_are_accepted_only_when_not_required() {
        let mut raw = MAVLinkV2MessageRaw::new();
        raw.serialize_message(
            MavHeader::default(),
            &MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()),
        );
        let raw = MAVLinkMessageRaw::V2(raw);
        let mut strict = signing(3, true);
        let mut lenient = signing(3, false);
        assert_eq!(strict.verify(&raw, T0), Verdict::Unsigned);
        assert!(!strict.accepts(Verdict::Unsigned));
        let v = lenient.verify(&raw, T0);
        assert!(lenient.accepts(v));
        assert!(!lenient.accepts(Verdict::BadSignature));
        assert!(!lenient.accepts(Verdict::Replayed));
    }

    #[test]
    fn key_files_in_three_formats() {
        let p = Path::new("k");
        let hex = "00112233445566778899aabbccddeeff00112233445566778899AABBCCDDEEFF";
        let k = SigningKey::parse(format!("  {hex}\n").as_bytes(), KeyFormat::Hex, p).unwrap();
        let mut expect = [0u8; 32];
        for (i, b) in expect.iter_mut().enumerate() {
            *b = ((i % 16) as u8) * 0x11;
        }
        assert_eq!(k, SigningKey::from_bytes(expect).unwrap());
        assert_eq!(format!("{k:?}"), "SigningKey(..)");
        assert_eq!(
            SigningKey::parse(&expect, KeyFormat::Raw, p).unwrap(),
            k,
            "raw"
        );
        assert!(matches!(
            SigningKey::parse(&expect[..31], KeyFormat::Raw, p),
            Err(KeyError::RawLength { len: 31, .. })
        ));
        assert!(matches!(
            SigningKey::parse(&hex.as_bytes()[..62], KeyFormat::Hex, p),
            Err(KeyError::Hex { .. })
        ));
        let not_hex = hex.replace('a', "g");
        let e = SigningKey::parse(not_hex.as_bytes(), KeyFormat::Hex, p).unwrap_err();
        assert!(e.to_string().contains("not hex digits"), "{e}");
        assert!(matches!(
            SigningKey::parse(&[b'0'; 64], KeyFormat::Hex, p),
            Err(KeyError::Zero { .. })
        ));
        // SHA-256("abc") (FIPS 180-2, appendix B.1).
        let abc = SigningKey::parse(b"abc\n", KeyFormat::Passphrase, p).unwrap();
        let fips = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";
        assert_eq!(
            abc,
            SigningKey::parse(fips.as_bytes(), KeyFormat::Hex, p).unwrap()
        );
        assert_eq!(abc, SigningKey::from_passphrase("abc"));
        assert!(SigningKey::parse(b"\n", KeyFormat::Passphrase, p).is_err());
        assert!(SigningKey::parse("å\n".as_bytes(), KeyFormat::Passphrase, p).is_err());
        assert!(matches!(
            SigningKey::load(Path::new("/nonexistent/key"), KeyFormat::Hex),
            Err(KeyError::Io { .. })
        ));
    }
}
