#!/usr/bin/env bash
# Soak run (issue 16 §4): runs a long world headless, samples the process's resident
# memory every few seconds, and checks the run's metrics for NaN.
#
#   scripts/soak/soak.sh [WORLD] [SEABAND_BINARY]
#
# Defaults: scripts/soak/field-virtual-obstacles-24h.toml and target/release/seaband
# (build it with `cargo build --release -p seaband-sim --bin seaband`; the dev profile
# works too, slower). Prints the RSS after the first minute of wall time, at the end and
# its maximum, the growth, and whether any metric is NaN. Exit status: 0 when the run
# finished, no metric is NaN and RSS grew by at most SOAK_MAX_GROWTH_KB (default 10240).
# SOAK_KEEP=FILE keeps the run's metrics (JSON). Not for CI: a 24 h simulated run takes
# minutes.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
world="${1:-$here/field-virtual-obstacles-24h.toml}"
bin="${2:-$root/target/release/seaband}"
max_growth_kb="${SOAK_MAX_GROWTH_KB:-10240}"
interval="${SOAK_INTERVAL_S:-5}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

start=$(date +%s)
"$bin" run "$world" --rerun off --json > "$out/metrics.json" 2> "$out/stderr" &
pid=$!
baseline="" ; max=0 ; last=0
while kill -0 "$pid" 2>/dev/null; do
  rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2>/dev/null || true)
  if [[ -n "$rss" ]]; then
    last=$rss
    (( rss > max )) && max=$rss
    if [[ -z "$baseline" && $(( $(date +%s) - start )) -ge 60 ]]; then baseline=$rss; fi
  fi
  sleep "$interval"
done
set +e; wait "$pid"; rc=$?; set -e
wall=$(( $(date +%s) - start ))
[[ -z "$baseline" ]] && baseline=$last
growth=$(( last - baseline ))
nan=$(python3 - "$out/metrics.json" <<'PY'
import json, math, sys
bad = []
def walk(v, path):
    if isinstance(v, float) and not math.isfinite(v):
        bad.append(path)
    elif isinstance(v, dict):
        for k, x in v.items(): walk(x, f"{path}.{k}")
    elif isinstance(v, list):
        for i, x in enumerate(v): walk(x, f"{path}[{i}]")
def const(name):
    bad.append(name)
    return float("nan")
try:
    walk(json.load(open(sys.argv[1]), parse_constant=const), "$")
except Exception as e:
    bad.append(f"unreadable metrics: {e}")
print(len(bad), *bad[:5])
PY
)
sim=$(python3 -c 'import json,sys; m=json.load(open(sys.argv[1]))["metrics"]; print(round(m["duration_s"], 1))' "$out/metrics.json" 2>/dev/null || echo "?")
echo "soak: $(basename "$world"): exit $rc, simulated ${sim} s in ${wall} s wall"
echo "soak: RSS after 1 min ${baseline} kB, at the end ${last} kB, max ${max} kB, growth ${growth} kB (limit ${max_growth_kb} kB)"
echo "soak: non-finite metrics: ${nan}"
grep -v '^$' "$out/stderr" | tail -3 || true
python3 - "$out/metrics.json" <<'PY' || true
import json, sys
m = json.load(open(sys.argv[1]))["metrics"]
print(f"soak: waypoints popped {m['waypoints_popped']}, planner updates {m['planner']['updates']}")
for e in m["expectations"]:
    print(f"soak: {'pass' if e['passed'] else 'FAIL'} {e['expectation']}: {e['measured']}")
PY
if [[ -n "${SOAK_KEEP:-}" ]]; then cp "$out/metrics.json" "$SOAK_KEEP"; fi
# rc 1 means an expectation failed: a result, reported above; other codes are errors.
if [[ $rc -gt 1 ]]; then exit "$rc"; fi
if [[ "${nan%% *}" != "0" ]]; then exit 3; fi
if (( growth > max_growth_kb )); then exit 4; fi
