#!/bin/bash
# One shard of a rollsweep sweep per array task. The shard comes from Slurm's
# SLURM_ARRAY_TASK_ID / _MIN / _COUNT, so the array must be contiguous (--array=0-3 or 1-4).
#   sbatch --array=0-3 sweeps/slurm/array.sbatch SPEC OUT_DIR
# OUT_DIR must be on a file system every node sees; each task writes its own part files
# there. Merge afterwards with merge.sbatch (submit.sh does both). A failed or cancelled
# task can simply be resubmitted: a shard resumes where it stopped.
#SBATCH --job-name=rollsweep
#SBATCH --cpus-per-task=2
#SBATCH --output=rollsweep-%A_%a.out
set -euo pipefail
SPEC=${1:?usage: sbatch --array=0-N array.sbatch SPEC OUT_DIR}
OUT=${2:?usage: sbatch --array=0-N array.sbatch SPEC OUT_DIR}
# The rollsweep binary (default: on PATH); the task's CPUs become its threads.
exec "${ROLLSWEEP:-rollsweep}" sweep "$SPEC" --out "$OUT" --threads "${SLURM_CPUS_PER_TASK:-0}" --quiet
