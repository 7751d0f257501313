#!/usr/bin/env bash
# One task of a seaband sweep as a Slurm job array: each array task runs one shard.
#
#   sbatch --array=0-15 scripts/slurm/sweep-array.sbatch SPEC.toml OUT_DIR
#
# `seaband sweep` takes its shard from SLURM_ARRAY_TASK_ID, _MIN, _STEP and _COUNT (the
# array may start anywhere: --array=1-16 works too) and its thread count from
# SLURM_CPUS_PER_TASK. A task that is re-run (requeued, pre-empted, `sbatch --array=7`
# again) resumes from its journal and writes the same file. `submit.sh` submits this
# array and the merge job that depends on it.
#
# Set SEABAND to the binary if `seaband` is not on PATH (e.g. target/release/seaband).
#SBATCH --job-name=seaband-sweep
#SBATCH --cpus-per-task=2
#SBATCH --output=seaband-sweep-%A_%a.out
set -euo pipefail
spec=${1:?usage: sbatch --array=0-N sweep-array.sbatch SPEC.toml OUT_DIR}
out=${2:?usage: sbatch --array=0-N sweep-array.sbatch SPEC.toml OUT_DIR}
exec "${SEABAND:-seaband}" sweep "$spec" --out "$out"
