#!/usr/bin/env bash
# The pilot on a Cortex-M7: builds the firmware in embedded/ (release, thumbv7em-none-eabihf,
# target-cpu=cortex-m7), runs it under QEMU's mps2-an500 with semihosting, and checks that its
# digests of the 6.2.2 field case equal the host's (fieldcase's `host_digest` example, the
# same `seaband_fieldcase::run` and `replay`): the closed-loop run as text, which is the same
# bits (floats print in shortest round-trip form; the FNV hash covers every step's τ and η),
# the replay of the recorded input step by step to 1e-9 (scripts/qemu/compare-digests.py says
# why not bit for bit). Prints the firmware's memory and instruction figures and the ELF's
# section sizes.
#
#   bash scripts/qemu/run-firmware.sh       # installs qemu-system-arm (as root) if missing
#
# QEMU runs with `-icount shift=0` (one instruction per nanosecond of virtual time), which the
# firmware's instruction count relies on; TIMEOUT (default 300 s) bounds the run.
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$(pwd)
t0=$(date +%s)
say() { printf '[qemu-firmware %3ss] %s\n' "$(($(date +%s) - t0))" "$*"; }

if ! command -v qemu-system-arm >/dev/null; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "qemu-system-arm is missing: apt-get install qemu-system-arm (as root)" >&2
    exit 2
  fi
  say "installing qemu-system-arm"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends qemu-system-arm >/dev/null
fi
rustup target list --installed | grep -q thumbv7em-none-eabihf || rustup target add thumbv7em-none-eabihf

say "building the firmware (release)"
# embedded/.cargo/config.toml (the target, the CPU, the linker script) applies from there.
(cd embedded && cargo build --release --locked)
elf="${CARGO_TARGET_DIR:-$repo/embedded/target}/thumbv7em-none-eabihf/release/seaband-firmware"
say "ELF sections (bytes): $(size -A "$elf" | awk '$1 ~ /^\.(vector_table|text|rodata|data|bss)$/ {printf "%s %s  ", $1, $2}')"

say "running it on qemu-system-arm -M mps2-an500"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
status=0
timeout "${TIMEOUT:-300}" qemu-system-arm -M mps2-an500 -nographic -monitor none -serial none \
  -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" \
  >"$out/firmware.txt" || status=$?
cat "$out/firmware.txt"
if [ "$status" -ne 0 ]; then
  echo "the firmware exited with status $status" >&2
  exit 1
fi

say "the same run on the host"
# With the whole workspace's features, as `cargo test --workspace` builds it (then this is
# no rebuild); `cargo run -p seaband-fieldcase` alone would rebuild the crates under it.
cargo build --quiet --workspace --example host_digest
"${CARGO_TARGET_DIR:-$repo/target}/debug/examples/host_digest" >"$out/host.txt"
python3 scripts/qemu/compare-digests.py "$out/firmware.txt" "$out/host.txt"
say "ok: the firmware's digest equals the host's (closed loop bit for bit, the replay to 1e-9)"
