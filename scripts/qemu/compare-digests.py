"""Compares the firmware's printout with the host's (scripts/qemu/run-firmware.sh).

Every `key=value` line must be equal as text (the closed-loop digest: bit for bit), except
the `replay_step=k:...` lines of the recorded-input replay, whose numbers must agree to
1e-9 (absolute, or relative above 1): the host's sin/cos/atan2 are glibc's and the
firmware's the libm crate's, which differ in the last bit for a few inputs. `#` lines
(the firmware's measurements) are skipped. Prints what differed; exit status 1 on a
mismatch.

    python3 scripts/qemu/compare-digests.py FIRMWARE.txt HOST.txt
"""
import sys

TOLERANCE = 1e-9


def read(path):
    return [line.rstrip("\n") for line in open(path) if line.strip() and not line.startswith("#")]


def main(firmware_path, host_path):
    firmware, host = read(firmware_path), read(host_path)
    if len(firmware) != len(host):
        print(f"{len(firmware)} lines from the firmware, {len(host)} from the host")
        return 1
    exact, close, worst = 0, 0, 0.0
    for a, b in zip(firmware, host):
        if a == b:
            exact += 1
            continue
        key_a, _, value_a = a.partition("=")
        key_b, _, value_b = b.partition("=")
        if key_a != key_b or key_a != "replay_step":
            print(f"differs:\n  firmware: {a}\n  host:     {b}")
            return 1
        step_a, _, xs_a = value_a.partition(":")
        step_b, _, xs_b = value_b.partition(":")
        xs_a, xs_b = [float(x) for x in xs_a.split(",")], [float(x) for x in xs_b.split(",")]
        if step_a != step_b or len(xs_a) != len(xs_b):
            print(f"differs:\n  firmware: {a}\n  host:     {b}")
            return 1
        for x, y in zip(xs_a, xs_b):
            d = abs(x - y)
            worst = max(worst, d)
            if d > TOLERANCE * max(1.0, abs(y)):
                print(f"replay step {step_a}: {x!r} (firmware) vs {y!r} (host), off by {d:.3g}")
                return 1
        close += 1
    print(f"{exact} lines bit-identical, {close} replay steps within {TOLERANCE:g} "
          f"(largest difference {worst:.3g})")
    return 0


if __name__ == "__main__":
    sys.exit(main(*sys.argv[1:3]))
