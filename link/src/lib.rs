//! `seaband-link`: MAVLink 2 over UDP as seaband speaks it — to ArduSub from
//! the driver, and to the driver from the simulator's software-in-the-loop
//! vehicle.
//!
//! * [`address`] — `udpin:HOST:PORT` / `udpout:HOST:PORT`;
//! * [`codec`] — one datagram ↔ frames of the `ardupilotmega` dialect, and the
//!   MAVLink 2 extension fields the dialect is built without;
//! * [`signing`] — MAVLink 2 message signing: keys from files, signing,
//!   verification with the spec's link-id and timestamp rules;
//! * [`endpoint`] — the UDP endpoint: peer filter, pinning and re-pinning,
//!   signing, counters;
//! * [`ardusub`] — ArduSub's flight-mode numbers and armed flag.
//!
//! It is I/O (a UDP socket) and knows nothing of planning or vehicles; the
//! planner crates never depend on it.
//!
//! ```
//! use seaband_link::address::{LinkAddress, parse_link_address};
//! use seaband_link::endpoint::{EndpointConfig, MavEndpoint};
//!
//! let vehicle = MavEndpoint::open(
//!     parse_link_address("udpin:127.0.0.1:0").unwrap(),
//!     EndpointConfig::new(1, 1, vec![(255, 196)]),
//! )
//! .unwrap();
//! let to = vehicle.local_addr().unwrap();
//! let mut gcs =
//!     MavEndpoint::open(LinkAddress::UdpOut(to), EndpointConfig::new(255, 196, vec![(1, 1)])).unwrap();
//! let hb = mavlink::dialects::ardupilotmega::MavMessage::HEARTBEAT(Default::default());
//! assert!(gcs.send(&hb));
//! ```

pub mod address;
pub mod ardusub;
pub mod codec;
pub mod endpoint;
pub mod signing;

pub use mavlink;
