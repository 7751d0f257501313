//! Failed motors reported over MAVLink (issue 16 §2): `ESC_INFO` with non-zero
//! `failure_flags` marks the thruster dead in the pilot, with
//! `[vehicle] failed_motors_from_esc = true`.

use std::net::UdpSocket;
use std::path::Path;

use mavlink::MavHeader;
use mavlink::dialects::ardupilotmega::{ESC_INFO_DATA, MavMessage};
use seaband_autopilot::ThrusterHealth;
use seaband_driver::band_nav::BandNavigator;
use seaband_driver::config::DriverConfig;
use seaband_driver::driver::Driver;
use seaband_link::codec::{decode_datagram, encode};

fn driver(extra: &str) -> Driver<BandNavigator> {
    let port = UdpSocket::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let text = format!(
        "[vehicle]\nmodel = \"unused.urdf\"\n{extra}\n[guidance]\npreset = \"simulation\"\n\
         [mission]\nwaypoints = [[8.0, 22.0, 3.0]]\n[link]\naddress = \"udpout:127.0.0.1:{port}\"\n"
    );
    let cfg = DriverConfig::parse(&text, Path::new("t.toml"), Path::new(".")).unwrap();
    let nav = BandNavigator::from_config(&cfg, &seaband_vehicles::builtin::argus_mini()).unwrap();
    Driver::new(cfg, nav).unwrap()
}

fn esc_info(sys: u8, index: u8, count: u8, failure_flags: [u16; 4]) -> Vec<u8> {
    let header = MavHeader {
        system_id: sys.into(),
        component_id: 1,
        sequence: 0,
    };
    let m = MavMessage::ESC_INFO(ESC_INFO_DATA {
        index,
        count,
        failure_flags,
        ..ESC_INFO_DATA::DEFAULT
    });
    encode(header, &m, None)
}

fn feed(d: &mut Driver<BandNavigator>, bytes: &[u8]) {
    for f in decode_datagram(bytes, None).frames {
        d.handle(f);
    }
}

fn health(d: &Driver<BandNavigator>) -> Vec<ThrusterHealth> {
    d.navigator().pilot().thruster_health().to_vec()
}

#[test]
fn esc_failure_flags_mark_thrusters_dead_and_back() {
    let mut d = driver("failed_motors = [5]\nfailed_motors_from_esc = true");
    let dead = ThrusterHealth::Dead;
    let ok = ThrusterHealth::Healthy;
    assert_eq!(health(&d), [ok, ok, ok, ok, ok, dead]);
    let nominal = d.navigator().pilot().guidance_params().u_max;
    // ESCs 0-3: ESC 0 (a horizontal thruster) failed: surge now limits U_max more than
    // the config's dead vertical thruster 5 did.
    feed(&mut d, &esc_info(1, 0, 6, [0x4, 0, 0, 0]));
    assert_eq!(health(&d), [dead, ok, ok, ok, ok, dead]);
    let u = d.navigator().pilot().guidance_params().u_max;
    assert!(u < nominal, "{u} vs {nominal}");
    // ESCs 4-7 of 6: ESC 4 failed, 5 reported healthy, 6 and 7 beyond `count` (ignored). The
    // config's motor 5 stays failed.
    feed(&mut d, &esc_info(1, 4, 6, [1, 0, 0xffff, 0xffff]));
    assert_eq!(health(&d), [dead, ok, ok, ok, dead, dead]);
    // ESC 0 recovers.
    feed(&mut d, &esc_info(1, 0, 6, [0, 0, 0, 0]));
    assert_eq!(health(&d), [ok, ok, ok, ok, dead, dead]);
    // From another system: ignored.
    feed(&mut d, &esc_info(42, 0, 6, [1, 1, 1, 1]));
    assert_eq!(health(&d), [ok, ok, ok, ok, dead, dead]);
}

#[test]
fn esc_info_is_ignored_unless_asked_for() {
    let mut d = driver("");
    feed(&mut d, &esc_info(1, 0, 6, [1, 1, 1, 1]));
    assert!(
        health(&d).iter().all(|h| *h == ThrusterHealth::Healthy),
        "{:?}",
        health(&d)
    );
    assert_eq!(d.link.counters.ignored, 1);
}
