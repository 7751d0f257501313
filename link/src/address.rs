//! MAVLink link addresses in the usual `udpin:` / `udpout:` notation (as
//! MAVProxy and pymavlink write them).
//!
//! * `udpin:HOST:PORT` — bind `HOST:PORT` and wait; the peer's address is
//!   learnt from its first accepted packet (and pinned, see
//!   [`crate::endpoint`]).
//! * `udpout:HOST:PORT` (or `udp:HOST:PORT`) — bind an ephemeral local port and
//!   send to `HOST:PORT`; only packets from exactly that address are accepted.

use std::net::{SocketAddr, ToSocketAddrs};

/// A parsed link address.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinkAddress {
    /// Bind this address and wait for the peer.
    UdpIn(SocketAddr),
    /// Send to this address from an ephemeral port.
    UdpOut(SocketAddr),
}

impl std::fmt::Display for LinkAddress {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::UdpIn(a) => write!(f, "udpin:{a}"),
            Self::UdpOut(a) => write!(f, "udpout:{a}"),
        }
    }
}

/// Errors of [`parse_link_address`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AddressError {
    /// Not `udpin:` or `udpout:`.
    #[error("`{0}`: expected `udpin:HOST:PORT` or `udpout:HOST:PORT`")]
    Scheme(String),
    /// The host or port does not resolve.
    #[error("`{0}`: not a HOST:PORT socket address")]
    Socket(String),
}

/// Parses `udpin:HOST:PORT` or `udpout:HOST:PORT` (`udp:` is `udpout:`).
pub fn parse_link_address(text: &str) -> Result<LinkAddress, AddressError> {
    let (scheme, rest) = text
        .split_once(':')
        .ok_or_else(|| AddressError::Scheme(text.to_owned()))?;
    if !matches!(scheme, "udpin" | "udpout" | "udp") {
        return Err(AddressError::Scheme(text.to_owned()));
    }
    let addr = rest
        .to_socket_addrs()
        .ok()
        .and_then(|mut a| a.next())
        .ok_or_else(|| AddressError::Socket(text.to_owned()))?;
    Ok(if scheme == "udpin" {
        LinkAddress::UdpIn(addr)
    } else {
        LinkAddress::UdpOut(addr)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_both_directions() {
        assert_eq!(
            parse_link_address("udpin:127.0.0.1:14550"),
            Ok(LinkAddress::UdpIn("127.0.0.1:14550".parse().unwrap()))
        );
        assert_eq!(
            parse_link_address("udpout:10.0.0.2:14551"),
            Ok(LinkAddress::UdpOut("10.0.0.2:14551".parse().unwrap()))
        );
        assert_eq!(
            parse_link_address("udp:10.0.0.2:14551"),
            Ok(LinkAddress::UdpOut("10.0.0.2:14551".parse().unwrap()))
        );
        assert_eq!(
            parse_link_address("udpin:127.0.0.1:14550")
                .unwrap()
                .to_string(),
            "udpin:127.0.0.1:14550"
        );
        assert!(matches!(
            parse_link_address("tcp:1.2.3.4:5"),
            Err(AddressError::Scheme(_))
        ));
        assert!(matches!(
            parse_link_address("udpin:nohost"),
            Err(AddressError::Socket(_))
        ));
        assert!(matches!(
            parse_link_address("udpin"),
            Err(AddressError::Scheme(_))
        ));
    }
}
