#!/usr/bin/env bash
# End-to-end check of seaband sweeps on a real Slurm: stands up a one-node cluster on this
# machine (munged, slurmctld, slurmd; state, spool, logs and sockets under a temporary
# directory; loopback only), submits a 4-task array of `sweeps/ci-smoke.toml` and the merge
# job that depends on it, and checks that the merged table equals an unsharded local run
# byte for byte (Parquet and CSV). Stops the daemons it started, by their PIDs.
#
#   bash scripts/slurm/e2e.sh            # as root; installs slurm-wlm and munge if missing
#
# SEABAND selects the binary (default: target/debug/seaband, built if missing);
# SPEC the sweep (default: sweeps/ci-smoke.toml); KEEP=1 keeps the temporary directory.
set -euo pipefail
cd "$(dirname "$0")/../.."
repo=$(pwd)
spec=${SPEC:-sweeps/ci-smoke.toml}
t0=$(date +%s)
say() { printf '[slurm-e2e %3ss] %s\n' "$(($(date +%s) - t0))" "$*"; }

if [ "$(id -u)" -ne 0 ]; then
  echo "e2e.sh runs the Slurm daemons as root (SlurmUser=root); run it as root" >&2
  exit 2
fi

# Packages (Debian's slurm-wlm and munge).
if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null || ! command -v munged >/dev/null; then
  say "installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi
say "$(slurmctld -V), $(munged -V 2>&1 | awk '{print $1; exit}')"

# The binary.
seaband=${SEABAND:-$repo/target/debug/seaband}
if [ -z "${SEABAND:-}" ]; then
  cargo build -q -p seaband-sim --bin seaband
fi
[ -x "$seaband" ] || { echo "no seaband binary at $seaband" >&2; exit 2; }

tmp=$(mktemp -d /tmp/seaband-slurm-e2e.XXXXXX)
mkdir -p "$tmp"/{munge,state,spool,log,out}
chmod 700 "$tmp/munge"
pids=()
cleanup() {
  local rc=$?
  for pid in "${pids[@]}"; do
    kill "$pid" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  if [ "$rc" -ne 0 ]; then
    echo "--- logs (failure) ---" >&2
    tail -n 40 "$tmp"/log/* 2>/dev/null >&2 || true
  fi
  if [ "$rc" -eq 0 ] && [ -z "${KEEP:-}" ]; then rm -rf "$tmp"; else echo "kept $tmp" >&2; fi
  exit "$rc"
}
trap cleanup EXIT

free_port() { # a TCP port nobody listens on
  local p
  for _ in $(seq 50); do
    p=$((20000 + RANDOM % 20000))
    if ! ss -ltnH "sport = :$p" 2>/dev/null | grep -q .; then echo "$p"; return; fi
  done
  echo "no free port" >&2; return 1
}

# munge first: slurmctld and slurmd authenticate every message through it.
mungekey --create --keyfile="$tmp/munge/munge.key" 2>/dev/null \
  || dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket"
munged --foreground --force --socket="$socket" --key-file="$tmp/munge/munge.key" \
  --pid-file="$tmp/munge/munged.pid" --seed-file="$tmp/munge/munged.seed" \
  --log-file="$tmp/log/munged.log" >"$tmp/log/munged.out" 2>&1 &
pids+=($!)
for _ in $(seq 100); do [ -S "$socket" ] && break; sleep 0.1; done
[ -S "$socket" ] || { echo "munged did not start" >&2; exit 1; }
echo ok | munge --socket="$socket" | unmunge --socket="$socket" >/dev/null
say "munged up"

# slurm.conf: one node, declared with its real CPUs and memory.
host=$(hostname -s)
node=$(slurmd -C | head -n1 | sed -e "s/^NodeName=[^ ]*/NodeName=$host/")
ctl_port=$(free_port)
d_port=$(free_port)
while [ "$d_port" = "$ctl_port" ]; do d_port=$(free_port); done
conf="$tmp/slurm.conf"
cat > "$conf" <<EOF
ClusterName=seaband-e2e
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctl_port
SlurmdPort=$d_port
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
ReturnToService=2
MinJobAge=600
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=e2e Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF="$conf"
say "node: $node"

slurmctld -D -f "$conf" >"$tmp/log/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$conf" -N "$host" >"$tmp/log/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 120); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  [ "$state" = "idle" ] && break
  sleep 0.5
done
[ "$state" = "idle" ] || { echo "the node did not come up (state: ${state:-none})" >&2; exit 1; }
say "cluster up: $(sinfo -h -o '%P %D %c %m %T')"

# The sweep on the cluster: a 4-task array starting at task id 1 (so the shard index comes
# from SLURM_ARRAY_TASK_ID - SLURM_ARRAY_TASK_MIN), then the merge after all succeed.
shards="$tmp/out/shards"
array=$(sbatch --parsable --array=1-4 --cpus-per-task=1 --chdir="$repo" \
  --output="$tmp/log/array-%A_%a.out" --export=ALL,SEABAND="$seaband" \
  scripts/slurm/sweep-array.sbatch "$spec" "$shards")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --chdir="$repo" \
  --output="$tmp/log/merge-%j.out" --export=ALL,SEABAND="$seaband" \
  scripts/slurm/sweep-merge.sbatch "$shards" "$tmp/out/cluster.parquet")
merge=${merge%%;*}
say "submitted array $array (tasks 1-4) and merge $merge (afterok:$array)"

job_state() { scontrol -o show job "$1" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | sort -u | cut -d= -f2 | tr '\n' ' '; }
for _ in $(seq 600); do
  s=$(job_state "$merge")
  case "$s" in
    *COMPLETED*|*FAILED*|*CANCELLED*|*TIMEOUT*|*NODE_FAIL*|*OUT_OF_MEMORY*) break ;;
  esac
  sleep 0.5
done
say "array: $(job_state "$array")| merge: $(job_state "$merge")"
if [ "$(job_state "$array")" != "COMPLETED " ] || [ "$(job_state "$merge")" != "COMPLETED " ]; then
  echo "the Slurm jobs did not all complete" >&2
  cat "$tmp"/log/array-*.out "$tmp"/log/merge-*.out >&2 2>/dev/null || true
  exit 1
fi
ls "$shards"/shard-*-of-4.json >/dev/null
"$seaband" sweep merge "$shards" -o "$tmp/out/cluster.csv" >/dev/null

# The same sweep, unsharded, here.
"$seaband" sweep "$spec" --shard 0/1 --out "$tmp/out/local" --quiet >/dev/null
"$seaband" sweep merge "$tmp/out/local" -o "$tmp/out/local.parquet" >/dev/null
"$seaband" sweep merge "$tmp/out/local" -o "$tmp/out/local.csv" >/dev/null
cmp "$tmp/out/cluster.parquet" "$tmp/out/local.parquet"
cmp "$tmp/out/cluster.csv" "$tmp/out/local.csv"
[ -s "$tmp/out/report.html" ]
cases=$(($(wc -l < "$tmp/out/local.csv") - 1))
say "PASS: 4 Slurm array tasks + merge = the unsharded run, byte for byte ($cases cases; $(stat -c %s "$tmp/out/local.parquet") B Parquet, CSV equal too)"
