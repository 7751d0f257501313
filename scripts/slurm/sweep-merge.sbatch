#!/usr/bin/env bash
# The merge job of a sweep: joins the shard files and writes the report. Submit it to run
# after the array (`submit.sh` does):
#
#   sbatch --dependency=afterok:ARRAY_JOB_ID scripts/slurm/sweep-merge.sbatch OUT_DIR [RESULTS]
#
# RESULTS defaults to OUT_DIR/results.parquet (`.csv` works too); the report goes beside
# it as report.html. Exits non-zero if a case is missing or a shard is of another spec.
#SBATCH --job-name=seaband-sweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=seaband-sweep-merge-%j.out
set -euo pipefail
out=${1:?usage: sbatch sweep-merge.sbatch OUT_DIR [RESULTS]}
results=${2:-$out/results.parquet}
seaband=${SEABAND:-seaband}
"$seaband" sweep merge "$out" -o "$results"
"$seaband" sweep report "$results" -o "$(dirname "$results")/report.html"
