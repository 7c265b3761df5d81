#!/bin/bash
# Merges the shards of a sweep once every array task succeeded:
#   sbatch --dependency=afterok:ARRAY_JOB_ID sweeps/slurm/merge.sbatch OUT_DIR
# `rollsweep merge` checks that every planned run is there exactly once and exits non-zero,
# naming the missing shards, if not.
#SBATCH --job-name=rollsweep-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=rollsweep-merge-%j.out
set -euo pipefail
OUT=${1:?usage: sbatch --dependency=afterok:ID merge.sbatch OUT_DIR}
exec "${ROLLSWEEP:-rollsweep}" merge "$OUT"
