#!/bin/bash
# Submits a sweep as a Slurm job array of N shards plus a merge job that runs when all of
# them succeeded:
#   sweeps/slurm/submit.sh SPEC OUT_DIR [N=4] [--wait]
# With --wait it blocks until the merge job ends and exits with its status (if a shard
# fails, the merge job is cancelled and this exits non-zero; run `rollsweep merge OUT_DIR`
# to see which shards are missing, resubmit them, then merge).
# --wait gives up after SUBMIT_WAIT_TIMEOUT_S seconds (default 86400, a day), exiting 2
# with the jobs left running (a queue that never schedules them must not hang a script).
# Extra sbatch options (partition, account, time) go in SBATCH_* environment variables,
# e.g. SBATCH_PARTITION=compute.
set -euo pipefail
SPEC=${1:?usage: submit.sh SPEC OUT_DIR [N] [--wait]}
OUT=${2:?usage: submit.sh SPEC OUT_DIR [N] [--wait]}
N=${3:-4}
WAIT=${4:-}
HERE=$(cd "$(dirname "$0")" && pwd)
# Absolute paths: the jobs may start in another directory.
SPEC=$(realpath "$SPEC")
OUT=$(realpath -m "$OUT")
array=$(sbatch --parsable --array=0-$((N - 1)) "$HERE/array.sbatch" "$SPEC" "$OUT")
array=${array%%;*}
echo "array job $array: $N shards of $SPEC into $OUT"
if [ "$WAIT" = "--wait" ]; then
  status=0
  limit=${SUBMIT_WAIT_TIMEOUT_S:-86400}
  merge=$(timeout "$limit" sbatch --parsable --wait --dependency=afterok:"$array" "$HERE/merge.sbatch" "$OUT") \
    || status=$?
  merge=${merge%%;*}
  if [ "$status" = 124 ]; then
    echo "gave up waiting after $limit s (SUBMIT_WAIT_TIMEOUT_S); the jobs are still queued or running:" \
      "see \`squeue -j $array\`, then \`rollsweep merge $OUT\`" >&2
    exit 2
  fi
  # sbatch --wait exits 0 for a job cancelled before it ran (a failed shard cancels the
  # merge through DependencyParameters=kill_invalid_depend), so ask for its final state.
  state=$(scontrol show job "$merge" -o 2>/dev/null | grep -o 'JobState=[A-Z_]*' | cut -d= -f2 || true)
  echo "merge job $merge: ${state:-unknown} (sbatch exit $status)"
  if [ "$status" != 0 ] || [ "$state" != COMPLETED ]; then
    echo "the merge did not complete: run \`rollsweep merge $OUT\` to see which shards are missing" >&2
    exit 1
  fi
else
  merge=$(sbatch --parsable --dependency=afterok:"$array" "$HERE/merge.sbatch" "$OUT")
  echo "merge job $merge: runs when every shard succeeded"
fi
