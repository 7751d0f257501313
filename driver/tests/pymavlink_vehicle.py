#!/usr/bin/env python3
"""A signed ArduSub stand-in written with pymavlink, an independent MAVLink 2
signing implementation, for driver/tests/signing.rs.

It binds 127.0.0.1 on a free port and prints the port. Then, for --duration
seconds, it sends HEARTBEAT (GUIDED, armed) and ATTITUDE + LOCAL_POSITION_NED,
signed with the shared key on link id 3, and checks every frame the driver
sends with pymavlink's own verifier (unsigned frames refused). After --attack-at
seconds it also sends, each --attacks times, frames the driver must refuse:

* unsigned LOCAL_POSITION_NED at x = 100 m;
* LOCAL_POSITION_NED at x = 100 m signed with another key;
* a replay of a validly signed frame captured earlier;
* HEARTBEAT on a new signing stream (link id 9) whose timestamp is two
  minutes old.

At the end it writes a JSON summary to --out.
"""

import argparse
import hashlib
import json
import socket
import struct
import time

from pymavlink.dialects.v20 import ardupilotmega as mavlink2

GUIDED = 4
EPOCH_2015 = 1420070400


def now_ts():
    return int((time.time() - EPOCH_2015) * 100_000)


def signer(key, link_id, timestamp=None):
    m = mavlink2.MAVLink(None, srcSystem=1, srcComponent=1)
    if key is not None:
        m.signing.secret_key = key
        m.signing.sign_outgoing = True
        m.signing.link_id = link_id
        m.signing.timestamp = now_ts() if timestamp is None else timestamp
    return m


def pack(m, msg):
    buf = msg.pack(m)
    m.seq = (m.seq + 1) % 256
    return bytes(buf)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--key-hex")
    ap.add_argument("--passphrase")
    ap.add_argument("--duration", type=float, default=4.0)
    ap.add_argument("--attack-at", type=float, default=1.5)
    ap.add_argument("--attacks", type=int, default=5)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    if a.passphrase is not None:
        # MAVProxy's `signing setup PASSPHRASE`: the key is SHA-256 of the text.
        key = hashlib.sha256(a.passphrase.encode("ascii")).digest()
    else:
        key = bytes.fromhex(a.key_hex)

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(0.01)
    print(sock.getsockname()[1], flush=True)

    tx = signer(key, 3)
    unsigned = signer(None, 0)
    forger = signer(hashlib.sha256(b"not the key").digest(), 3)
    stale = signer(key, 9, now_ts() - 120 * 100_000)
    rx = mavlink2.MAVLink(None)
    rx.signing.secret_key = key  # no allow_unsigned_callback: unsigned is refused

    driver = None
    captured = None
    summary = {
        "driver_frames": 0,
        "driver_unsigned": 0,
        "driver_rejected": 0,
        "heartbeats": 0,
        "setpoints": 0,
        "moving_setpoints": 0,
        "link_ids": [],
        "timestamps_increasing": True,
        "attacks_sent": 0,
    }
    last_ts = -1
    link_ids = set()
    start = time.time()
    next_hb = start
    next_state = start
    attacked = False
    boot_ms = 0
    while time.time() - start < a.duration:
        t = time.time()
        if driver is not None and t >= next_hb:
            hb = tx.heartbeat_encode(
                mavlink2.MAV_TYPE_SUBMARINE,
                mavlink2.MAV_AUTOPILOT_ARDUPILOTMEGA,
                mavlink2.MAV_MODE_FLAG_CUSTOM_MODE_ENABLED | mavlink2.MAV_MODE_FLAG_SAFETY_ARMED,
                GUIDED,
                mavlink2.MAV_STATE_ACTIVE,
            )
            sock.sendto(pack(tx, hb), driver)
            next_hb += 0.25
        if driver is not None and t >= next_state:
            boot_ms += 50
            att = tx.attitude_encode(boot_ms, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
            pos = tx.local_position_ned_encode(boot_ms, 8.0, 13.0, 3.0, 0.0, 0.0, 0.0)
            # Signed in the order sent: the timestamps of one stream must increase.
            first = pack(tx, att)
            frame = pack(tx, pos)
            if captured is None and t - start > 0.5:
                captured = frame
            sock.sendto(first + frame, driver)
            next_state += 0.05
        if driver is not None and not attacked and t - start >= a.attack_at and captured:
            attacked = True
            for k in range(a.attacks):
                spoof = dict(time_boot_ms=boot_ms + 1, x=100.0, y=100.0, z=10.0, vx=0.0, vy=0.0, vz=0.0)
                sock.sendto(pack(unsigned, unsigned.local_position_ned_encode(**spoof)), driver)
                sock.sendto(pack(forger, forger.local_position_ned_encode(**spoof)), driver)
                sock.sendto(captured, driver)
                hb = stale.heartbeat_encode(
                    mavlink2.MAV_TYPE_SUBMARINE,
                    mavlink2.MAV_AUTOPILOT_ARDUPILOTMEGA,
                    0,
                    0,
                    mavlink2.MAV_STATE_ACTIVE,
                )
                sock.sendto(pack(stale, hb), driver)
                summary["attacks_sent"] += 1
        try:
            data, addr = sock.recvfrom(65536)
        except socket.timeout:
            continue
        if driver is None:
            driver = addr
        # Independent of pymavlink's verifier: the signed flag and the signature
        # block's link id and timestamp, read from the bytes.
        if len(data) >= 10 and data[0] == 0xFD:
            signed = data[2] & 0x01
            if not signed:
                summary["driver_unsigned"] += 1
            else:
                link_id = data[-13]
                ts_low, ts_high = struct.unpack("<IH", data[-12:-6])
                ts = ts_low + (ts_high << 32)
                link_ids.add(link_id)
                if ts <= last_ts:
                    summary["timestamps_increasing"] = False
                last_ts = ts
        try:
            msgs = rx.parse_buffer(data) or []
        except mavlink2.MAVError:
            summary["driver_rejected"] += 1
            continue
        for m in msgs:
            summary["driver_frames"] += 1
            name = m.get_type()
            if name == "HEARTBEAT":
                summary["heartbeats"] += 1
            elif name == "SET_POSITION_TARGET_LOCAL_NED":
                summary["setpoints"] += 1
                if (m.vx ** 2 + m.vy ** 2 + m.vz ** 2) ** 0.5 > 0.04:
                    summary["moving_setpoints"] += 1
    summary["goodsig"] = rx.signing.goodsig_count
    summary["badsig"] = rx.signing.badsig_count
    summary["link_ids"] = sorted(link_ids)
    with open(a.out, "w") as f:
        json.dump(summary, f)


if __name__ == "__main__":
    main()
