#!/usr/bin/env bash
# Submits a seaband sweep to Slurm: an array of SHARDS tasks and the merge job that runs
# once every task has succeeded (--dependency=afterok).
#
#   scripts/slurm/submit.sh SPEC.toml OUT_DIR SHARDS [sbatch options...]
#
# e.g. scripts/slurm/submit.sh sweeps/field-virtual-obstacles-current.toml \
#        /scratch/$USER/fvo 32 --partition=short --time=00:30:00
# Prints the two job ids. OUT_DIR must be on a filesystem every node sees.
set -euo pipefail
spec=${1:?usage: submit.sh SPEC.toml OUT_DIR SHARDS [sbatch options...]}
out=${2:?usage: submit.sh SPEC.toml OUT_DIR SHARDS [sbatch options...]}
shards=${3:?usage: submit.sh SPEC.toml OUT_DIR SHARDS [sbatch options...]}
shift 3
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
array=$(sbatch --parsable --array="0-$((shards - 1))" --output="$out/slurm-%A_%a.out" "$@" \
  "$here/sweep-array.sbatch" "$spec" "$out")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --output="$out/slurm-merge-%j.out" "$@" \
  "$here/sweep-merge.sbatch" "$out")
merge=${merge%%;*}
echo "array job $array ($shards tasks), merge job $merge (after all of $array succeed)"
