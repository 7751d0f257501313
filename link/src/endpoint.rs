//! The MAVLink endpoint: one UDP socket, MAVLink 2 framing, signing, and the
//! peer filter.
//!
//! Only the configured peers get through. A datagram is accepted only if it
//! comes from the link's peer address — `udpout:` the configured one;
//! `udpin:` the source of the first datagram with an accepted frame, pinned
//! from then on, and only from [`EndpointConfig::allowed_ips`] if that is not
//! empty — and then each frame in it only if it carries one of
//! [`EndpointConfig::peers`] as `(system id, component id)` and, on a signed
//! link, passes [`LinkSigning`]. Everything else is counted in
//! [`LinkCounters`] and dropped.
//!
//! **Re-pinning** (`udpin:` only). A vehicle behind a companion router comes
//! back from a new source port when the router restarts. A datagram from
//! another address re-pins the link to that address when all of these hold:
//!
//! 1. re-pinning is configured ([`EndpointConfig::repin`]) and
//!    [`EndpointConfig::allowed_ips`] is not empty and lists the new source's
//!    IP (with an empty list any host could take the link over, so there is
//!    no re-pinning);
//! 2. the pinned peer has sent nothing accepted for [`Repin::silence`] (a
//!    live peer is never displaced);
//! 3. the datagram holds an accepted `HEARTBEAT` from exactly [`Repin::id`],
//!    the vehicle's `(system id, component id)` — with its signature checked
//!    on a signed link.
//!
//! The datagram that re-pins is then handled as usual; anything else from a
//! new address counts as `wrong_address`.

use std::io::ErrorKind;
use std::net::{IpAddr, SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use mavlink::MavHeader;
use mavlink::dialects::ardupilotmega::MavMessage;

use crate::address::LinkAddress;
use crate::codec::{Frame, decode_datagram, encode};
use crate::signing::{LinkSigning, SigningConfig, Verdict, timestamp_now};

/// Who may re-pin a `udpin:` link, and when (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Repin {
    /// The vehicle's `(system id, component id)`: only its `HEARTBEAT` re-pins.
    pub id: (u8, u8),
    /// How long the pinned peer must have been silent.
    pub silence: Duration,
}

/// What the endpoint is and accepts.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EndpointConfig {
    /// Our system id in the frames we send.
    pub system_id: u8,
    /// Our component id in the frames we send.
    pub component_id: u8,
    /// The `(system id, component id)` pairs whose frames are accepted.
    pub peers: Vec<(u8, u8)>,
    /// `udpin:`: accept datagrams only from these source IPs (empty: any).
    /// Ignored with `udpout:`.
    pub allowed_ips: Vec<IpAddr>,
    /// `udpin:` re-pinning (`None`: the first peer stays pinned).
    pub repin: Option<Repin>,
    /// MAVLink 2 signing (`None`: send unsigned, accept signed frames unchecked).
    pub signing: Option<SigningConfig>,
}

impl EndpointConfig {
    /// Sends as `(system_id, component_id)`, accepts `peers`, no IP
    /// restriction, no re-pinning, no signing.
    pub fn new(system_id: u8, component_id: u8, peers: Vec<(u8, u8)>) -> Self {
        Self {
            system_id,
            component_id,
            peers,
            allowed_ips: Vec::new(),
            repin: None,
            signing: None,
        }
    }
}

/// Counters of a link (all since it was opened).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct LinkCounters {
    /// Datagrams received on the socket.
    pub datagrams: u64,
    /// Frames accepted (right address, right ids, signature as required).
    pub accepted: u64,
    /// Datagrams (or parts of them) that are no valid MAVLink frame of the dialect.
    pub malformed: u64,
    /// Valid frames from a `(system, component)` that is not a peer.
    pub unknown_peer: u64,
    /// Datagrams from a source address that is not the peer's.
    pub wrong_address: u64,
    /// Unsigned frames refused on a link that requires signing.
    pub unsigned: u64,
    /// Frames whose signature does not match.
    pub bad_signature: u64,
    /// Signed frames whose timestamp is not newer than their stream's last one.
    pub replayed: u64,
    /// Signed frames opening a stream with a timestamp more than a minute old.
    pub stale_stream: u64,
    /// Times a `udpin:` link was re-pinned to a new peer address.
    pub repins: u64,
    /// Accepted messages the endpoint's user cannot act on (counted by the user).
    pub unexpected: u64,
    /// Accepted messages the endpoint's user ignores by design, e.g. ordinary
    /// telemetry (counted by the user).
    pub ignored: u64,
    /// Frames sent.
    pub sent: u64,
    /// Send failures (e.g. no peer address yet, ICMP unreachable).
    pub send_errors: u64,
}

/// A MAVLink-over-UDP endpoint with a peer filter (see the [module docs](self)).
#[derive(Debug)]
pub struct MavEndpoint {
    socket: UdpSocket,
    fixed_peer: bool,
    peer: Option<SocketAddr>,
    last_peer_rx: Option<Instant>,
    cfg: EndpointConfig,
    signing: Option<LinkSigning>,
    sequence: u8,
    /// Counters.
    pub counters: LinkCounters,
    buf: Vec<u8>,
}

impl MavEndpoint {
    /// Opens the socket for `address`.
    pub fn open(address: LinkAddress, cfg: EndpointConfig) -> std::io::Result<Self> {
        let (socket, peer, fixed_peer) = match address {
            LinkAddress::UdpIn(bind) => (UdpSocket::bind(bind)?, None, false),
            LinkAddress::UdpOut(to) => {
                let local = SocketAddr::new(
                    if to.is_ipv4() {
                        IpAddr::from([0u8; 4])
                    } else {
                        IpAddr::from([0u16; 8])
                    },
                    0,
                );
                (UdpSocket::bind(local)?, Some(to), true)
            }
        };
        Ok(Self {
            socket,
            fixed_peer,
            peer,
            last_peer_rx: None,
            signing: cfg.signing.clone().map(LinkSigning::new),
            cfg,
            sequence: 0,
            counters: LinkCounters::default(),
            buf: vec![0; 65536],
        })
    }

    /// The local socket address.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// The peer's address, once known.
    pub fn peer(&self) -> Option<SocketAddr> {
        self.peer
    }

    /// Whether the link signs what it sends.
    pub fn is_signing(&self) -> bool {
        self.signing.is_some()
    }

    /// Waits up to `timeout` (`None`: do not wait) for one datagram and returns
    /// its accepted frames (possibly none). `Ok(None)`: nothing arrived.
    pub fn recv(&mut self, timeout: Option<Duration>) -> std::io::Result<Option<Vec<Frame>>> {
        match timeout {
            None => self.socket.set_nonblocking(true)?,
            Some(t) => {
                self.socket.set_nonblocking(false)?;
                self.socket
                    .set_read_timeout(Some(t.max(Duration::from_micros(100))))?;
            }
        }
        let (n, from) = match self.socket.recv_from(&mut self.buf) {
            Ok(x) => x,
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted
                ) =>
            {
                return Ok(None);
            }
            // An ICMP "port unreachable" from an earlier send shows up here on Linux.
            Err(e) if e.kind() == ErrorKind::ConnectionRefused => return Ok(Some(Vec::new())),
            Err(e) => return Err(e),
        };
        self.counters.datagrams += 1;
        let ip_ok = self.cfg.allowed_ips.is_empty() || self.cfg.allowed_ips.contains(&from.ip());
        let from_peer = match self.peer {
            Some(p) => p == from,
            None => ip_ok,
        };
        if !from_peer && !self.may_repin(from) {
            self.counters.wrong_address += 1;
            return Ok(Some(Vec::new()));
        }
        let now = timestamp_now();
        let decoded = decode_datagram(&self.buf[..n], self.signing.as_mut().map(|s| (s, now)));
        if !from_peer {
            // A re-pin candidate: it must hold an accepted HEARTBEAT from the vehicle.
            let Some(repin) = self.cfg.repin else {
                self.counters.wrong_address += 1;
                return Ok(Some(Vec::new()));
            };
            let vehicle_heartbeat = decoded.frames.iter().any(|f| {
                matches!(f.message, MavMessage::HEARTBEAT(_))
                    && id_of(&f.header) == Some(repin.id)
                    && self.signature_ok(f.verdict)
            });
            if !vehicle_heartbeat {
                self.counters.wrong_address += 1;
                return Ok(Some(Vec::new()));
            }
            self.peer = Some(from);
            self.counters.repins += 1;
        }
        if decoded.malformed {
            self.counters.malformed += 1;
        }
        let mut accepted = Vec::with_capacity(decoded.frames.len());
        for f in decoded.frames {
            if !id_of(&f.header).is_some_and(|id| self.cfg.peers.contains(&id)) {
                self.counters.unknown_peer += 1;
                continue;
            }
            if !self.signature_ok(f.verdict) {
                match f.verdict {
                    Verdict::Unsigned => self.counters.unsigned += 1,
                    Verdict::BadSignature => self.counters.bad_signature += 1,
                    Verdict::Replayed => self.counters.replayed += 1,
                    Verdict::StaleStream => self.counters.stale_stream += 1,
                    Verdict::Signed => {}
                }
                continue;
            }
            accepted.push(f);
        }
        if !accepted.is_empty() {
            if self.peer.is_none() && !self.fixed_peer {
                self.peer = Some(from);
            }
            self.last_peer_rx = Some(Instant::now());
        }
        self.counters.accepted += accepted.len() as u64;
        Ok(Some(accepted))
    }

    fn signature_ok(&self, v: Verdict) -> bool {
        self.signing.as_ref().is_none_or(|s| s.accepts(v))
    }

    fn may_repin(&self, from: SocketAddr) -> bool {
        let Some(repin) = self.cfg.repin else {
            return false;
        };
        !self.fixed_peer
            && self.cfg.allowed_ips.contains(&from.ip())
            && self
                .last_peer_rx
                .is_none_or(|t| t.elapsed() >= repin.silence)
    }

    /// Sends `msg` to the peer as one MAVLink 2 frame (signed on a signed
    /// link). Counts (and returns) failures; without a known peer (`udpin:`
    /// before the first packet) nothing is sent.
    pub fn send(&mut self, msg: &MavMessage) -> bool {
        self.send_all(std::slice::from_ref(msg))
    }

    /// Sends `msgs` to the peer in one datagram (see [`Self::send`]).
    pub fn send_all(&mut self, msgs: &[MavMessage]) -> bool {
        let Some(peer) = self.peer else {
            self.counters.send_errors += msgs.len() as u64;
            return false;
        };
        let now = timestamp_now();
        let mut bytes = Vec::with_capacity(64 * msgs.len());
        for m in msgs {
            let header = MavHeader {
                system_id: self.cfg.system_id.into(),
                component_id: self.cfg.component_id,
                sequence: self.sequence,
            };
            self.sequence = self.sequence.wrapping_add(1);
            bytes.extend(encode(header, m, self.signing.as_mut().map(|s| (s, now))));
        }
        match self.socket.send_to(&bytes, peer) {
            Ok(_) => {
                self.counters.sent += msgs.len() as u64;
                true
            }
            Err(_) => {
                self.counters.send_errors += msgs.len() as u64;
                false
            }
        }
    }
}

/// The sender's `(system id, component id)`, if the system id fits MAVLink's 8 bits.
fn id_of(h: &MavHeader) -> Option<(u8, u8)> {
    u8::try_from(h.system_id).ok().map(|s| (s, h.component_id))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signing::SigningKey;
    use mavlink::dialects::ardupilotmega::HEARTBEAT_DATA;

    fn heartbeat() -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA::default())
    }

    fn frame(sys: u8, comp: u8, m: &MavMessage) -> Vec<u8> {
        let h = MavHeader {
            system_id: sys.into(),
            component_id: comp,
            sequence: 0,
        };
        encode(h, m, None)
    }

    fn udpin(cfg: EndpointConfig) -> MavEndpoint {
        MavEndpoint::open(LinkAddress::UdpIn("127.0.0.1:0".parse().unwrap()), cfg).unwrap()
    }

    const T: Option<Duration> = Some(Duration::from_millis(500));

    #[test]
    fn only_configured_peers_are_accepted() {
        let mut vehicle = udpin(EndpointConfig::new(1, 1, vec![(255, 196)]));
        let vaddr = vehicle.local_addr().unwrap();
        let mut gcs = MavEndpoint::open(
            LinkAddress::UdpOut(vaddr),
            EndpointConfig::new(255, 196, vec![(1, 1)]),
        )
        .unwrap();
        let intruder = UdpSocket::bind("127.0.0.1:0").unwrap();

        // Garbage first: counted, and it does not pin the peer address.
        intruder.send_to(b"\xfd\x09garbage", vaddr).unwrap();
        assert_eq!(vehicle.recv(T).unwrap().unwrap().len(), 0);
        assert_eq!(vehicle.counters.malformed, 1);
        assert_eq!(vehicle.peer(), None);
        // A valid frame from an unknown system id: counted, dropped.
        intruder
            .send_to(&frame(42, 1, &heartbeat()), vaddr)
            .unwrap();
        assert_eq!(vehicle.recv(T).unwrap().unwrap().len(), 0);
        assert_eq!(vehicle.counters.unknown_peer, 1);
        // The GCS is accepted and pinned.
        assert!(gcs.send(&heartbeat()));
        assert_eq!(vehicle.recv(T).unwrap().unwrap().len(), 1);
        let gcs_port = gcs.local_addr().unwrap().port();
        assert_eq!(
            vehicle.peer(),
            Some(SocketAddr::new("127.0.0.1".parse().unwrap(), gcs_port))
        );
        // Now even a correctly-addressed frame from another socket is refused.
        intruder
            .send_to(&frame(255, 196, &heartbeat()), vaddr)
            .unwrap();
        assert_eq!(vehicle.recv(T).unwrap().unwrap().len(), 0);
        assert_eq!(vehicle.counters.wrong_address, 1);
        // A source-IP restriction refuses even a first packet from elsewhere.
        let mut strict = udpin(EndpointConfig {
            allowed_ips: vec!["10.1.2.3".parse().unwrap()],
            ..EndpointConfig::new(1, 1, vec![(255, 196)])
        });
        intruder
            .send_to(&frame(255, 196, &heartbeat()), strict.local_addr().unwrap())
            .unwrap();
        assert_eq!(strict.recv(T).unwrap().unwrap().len(), 0);
        assert_eq!(strict.counters.wrong_address, 1);
        assert_eq!(strict.peer(), None);
        // And the vehicle can answer, several messages in one datagram.
        assert!(vehicle.send_all(&[heartbeat(), heartbeat()]));
        let got = gcs.recv(T).unwrap().unwrap();
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].header.sequence, 0);
        assert_eq!(got[1].header.sequence, 1);
        assert_eq!(gcs.counters.accepted, 2);
        assert_eq!(vehicle.counters.sent, 2);
        assert_eq!(vehicle.recv(Some(Duration::from_millis(20))).unwrap(), None);
    }

    #[test]
    fn a_silent_vehicle_is_re_pinned_only_by_its_own_heartbeat_from_an_allowed_ip() {
        let silence = Duration::from_millis(200);
        let mut gcs = udpin(EndpointConfig {
            allowed_ips: vec!["127.0.0.1".parse().unwrap()],
            repin: Some(Repin {
                id: (1, 1),
                silence,
            }),
            ..EndpointConfig::new(255, 196, vec![(1, 1), (250, 190)])
        });
        let to = gcs.local_addr().unwrap();
        let old = UdpSocket::bind("127.0.0.1:0").unwrap();
        let new = UdpSocket::bind("127.0.0.1:0").unwrap();
        old.send_to(&frame(1, 1, &heartbeat()), to).unwrap();
        assert_eq!(gcs.recv(T).unwrap().unwrap().len(), 1);
        assert_eq!(gcs.peer(), Some(old.local_addr().unwrap()));
        // The old peer is alive: a heartbeat from a new port does not re-pin.
        new.send_to(&frame(1, 1, &heartbeat()), to).unwrap();
        assert!(gcs.recv(T).unwrap().unwrap().is_empty());
        assert_eq!(gcs.counters.wrong_address, 1);
        std::thread::sleep(silence + Duration::from_millis(50));
        // Silent now; still, neither another system's heartbeat, nor a mission
        // peer's, nor the vehicle's non-heartbeat message re-pins.
        for f in [
            frame(42, 1, &heartbeat()),
            frame(250, 190, &heartbeat()),
            frame(
                1,
                1,
                &MavMessage::ATTITUDE(mavlink::dialects::ardupilotmega::ATTITUDE_DATA::default()),
            ),
        ] {
            new.send_to(&f, to).unwrap();
            assert!(gcs.recv(T).unwrap().unwrap().is_empty());
        }
        assert_eq!(gcs.counters.wrong_address, 4);
        assert_eq!(gcs.peer(), Some(old.local_addr().unwrap()));
        // The vehicle's heartbeat from the new port re-pins.
        new.send_to(&frame(1, 1, &heartbeat()), to).unwrap();
        assert_eq!(gcs.recv(T).unwrap().unwrap().len(), 1);
        assert_eq!(gcs.peer(), Some(new.local_addr().unwrap()));
        assert_eq!(gcs.counters.repins, 1);
        // ... and the old address is now the wrong one.
        old.send_to(&frame(1, 1, &heartbeat()), to).unwrap();
        assert!(gcs.recv(T).unwrap().unwrap().is_empty());
        assert_eq!(gcs.counters.wrong_address, 5);
    }

    #[test]
    fn no_re_pinning_without_an_ip_allow_list() {
        let mut gcs = udpin(EndpointConfig {
            repin: Some(Repin {
                id: (1, 1),
                silence: Duration::ZERO,
            }),
            ..EndpointConfig::new(255, 196, vec![(1, 1)])
        });
        let to = gcs.local_addr().unwrap();
        let old = UdpSocket::bind("127.0.0.1:0").unwrap();
        let new = UdpSocket::bind("127.0.0.1:0").unwrap();
        old.send_to(&frame(1, 1, &heartbeat()), to).unwrap();
        assert_eq!(gcs.recv(T).unwrap().unwrap().len(), 1);
        new.send_to(&frame(1, 1, &heartbeat()), to).unwrap();
        assert!(gcs.recv(T).unwrap().unwrap().is_empty());
        assert_eq!(gcs.peer(), Some(old.local_addr().unwrap()));
        assert_eq!(gcs.counters.repins, 0);
    }

    #[test]
    fn a_signed_link_refuses_unsigned_and_foreign_frames_and_counts_them() {
        let signing = |key: &str| SigningConfig {
            key: SigningKey::from_passphrase(key),
            link_id: 1,
            require_signed: true,
        };
        let mut gcs = udpin(EndpointConfig {
            signing: Some(signing("right")),
            ..EndpointConfig::new(255, 196, vec![(1, 1)])
        });
        let to = gcs.local_addr().unwrap();
        let mut vehicle = MavEndpoint::open(
            LinkAddress::UdpOut(to),
            EndpointConfig {
                signing: Some(signing("right")),
                ..EndpointConfig::new(1, 1, vec![(255, 196)])
            },
        )
        .unwrap();
        let mut forger = MavEndpoint::open(
            LinkAddress::UdpOut(to),
            EndpointConfig {
                signing: Some(signing("wrong")),
                ..EndpointConfig::new(1, 1, vec![(255, 196)])
            },
        )
        .unwrap();
        let plain = UdpSocket::bind("127.0.0.1:0").unwrap();
        // Nothing unsigned or forged pins the link.
        plain.send_to(&frame(1, 1, &heartbeat()), to).unwrap();
        assert!(gcs.recv(T).unwrap().unwrap().is_empty());
        assert!(forger.send(&heartbeat()));
        assert!(gcs.recv(T).unwrap().unwrap().is_empty());
        assert_eq!(gcs.peer(), None);
        assert_eq!((gcs.counters.unsigned, gcs.counters.bad_signature), (1, 1));
        assert!(vehicle.send(&heartbeat()));
        let got = gcs.recv(T).unwrap().unwrap();
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].verdict, Verdict::Signed);
        assert!(gcs.is_signing());
        // Our answer is signed and verifies at the vehicle.
        assert!(gcs.send(&heartbeat()));
        let back = vehicle.recv(T).unwrap().unwrap();
        assert_eq!(back.len(), 1);
        assert_eq!(back[0].verdict, Verdict::Signed);
    }
}
