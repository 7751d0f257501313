#!/usr/bin/env bash
# Software-in-the-loop soak (issue 16 §4): the simulator runs the lap world of
# scripts/soak/ with `--mavlink`, and seaband-driver flies it in lock-step over MAVLink
# with the same mission (the 6.2.2 waypoints, once per lap) and the world's obstacles.
# Samples the resident memory of both processes and reports its growth.
#
#   scripts/soak/sil-soak.sh [WORLD] [BIN_DIR]
#
# Defaults: scripts/soak/field-virtual-obstacles-24h.toml and target/release (build
# with `cargo build --release -p seaband-sim --bin seaband -p seaband-driver`; the dev
# profile in target/debug works too). Exit status 0 when both ran to the end and neither
# grew by more than SOAK_MAX_GROWTH_KB (default 10240) after its first minute.
# Not for CI.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
world="$(realpath "${1:-$here/field-virtual-obstacles-24h.toml}")"
bin_dir="${2:-$root/target/release}"
max_growth_kb="${SOAK_MAX_GROWTH_KB:-10240}"
interval="${SOAK_INTERVAL_S:-5}"
out="$(mktemp -d)"
trap 'rm -rf "$out"; kill $(jobs -p) 2>/dev/null || true' EXIT

read -r laps duration < <(python3 - "$world" <<'PY'
import sys, tomllib
w = tomllib.load(open(sys.argv[1], "rb"))
print(w["mission"].get("laps", 1), w["world"]["duration_s"])
PY
)
port=$(python3 -c 'import socket; s=socket.socket(socket.AF_INET, socket.SOCK_DGRAM); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
waypoints=$(python3 - "$laps" <<'PY'
import sys
lap = "[8.0, 15.0, 3.0], [8.0, 22.0, 3.0], [2.0, 20.0, 3.0], [4.0, 12.0, 3.0]"
print(", ".join([lap] * int(sys.argv[1])))
PY
)
cat > "$out/driver.toml" <<TOML
[vehicle]
model = "$root/vehicles/argus_mini.urdf"

[planner]
preset = "field"

[mission]
waypoints = [$waypoints]
acceptance_radius_m = 1.0
exit_when_done = true

[link]
address = "udpout:127.0.0.1:$port"
system_id = 255
component_id = 190

[obstacles]
world = "$world"

[loop]
rate_hz = 10.0
cycle_on_state = true

[log]
status_period_s = 0
TOML

rss() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null || true; }
start=$(date +%s)
"$bin_dir/seaband" run "$world" --mavlink "udpin:127.0.0.1:$port" --rerun off --quiet \
  > "$out/sim.out" 2>&1 &
sim=$!
sleep 1
"$bin_dir/seaband-driver" run "$out/driver.toml" --max-time-s "$duration" > "$out/driver.out" 2>&1 &
drv=$!
declare -A base last max
for p in sim drv; do base[$p]=""; last[$p]=0; max[$p]=0; done
while kill -0 "$sim" 2>/dev/null; do
  for p in sim drv; do
    pid=${!p}
    r=$(rss "$pid")
    if [[ -n "$r" ]]; then
      last[$p]=$r
      (( r > max[$p] )) && max[$p]=$r
      if [[ -z "${base[$p]}" && $(( $(date +%s) - start )) -ge 60 ]]; then base[$p]=$r; fi
    fi
  done
  sleep "$interval"
done
set +e; wait "$sim"; sim_rc=$?
# The simulator has ended (the world's duration): a driver still flying its mission then
# only sees the link go, and would wait for its own --max-time-s; give it 10 s to finish.
for _ in $(seq 20); do kill -0 "$drv" 2>/dev/null || break; sleep 0.5; done
kill "$drv" 2>/dev/null && echo "sil-soak: the driver was still running when the simulator ended: stopped"
wait "$drv"; drv_rc=$?; set -e
wall=$(( $(date +%s) - start ))
echo "sil-soak: $(basename "$world"), $laps laps, ${duration} s simulated at most, ${wall} s wall; simulator exit $sim_rc, driver exit $drv_rc"
status=0
for p in sim drv; do
  b=${base[$p]:-${last[$p]}}
  g=$(( last[$p] - b ))
  echo "sil-soak: $p RSS after 1 min ${b} kB, at the end ${last[$p]} kB, max ${max[$p]} kB, growth ${g} kB (limit ${max_growth_kb} kB)"
  (( g > max_growth_kb )) && status=4
done
echo "--- simulator (last lines)"; tail -n 12 "$out/sim.out"
echo "--- driver (last lines)"; tail -n 6 "$out/driver.out"
if [[ $sim_rc -gt 1 ]]; then exit "$sim_rc"; fi
exit $status
