#!/usr/bin/env bash
# A sharded `anteumbler evaluate` as a Slurm job array, one shard per array task.
#
#   1. N=$(anteumbler evaluate --list-cells)           # work units: the most useful shards
#   2. sbatch --array=1-$N slurm_evaluate.sh            # or fewer tasks: --array=1-4
#   3. sbatch --dependency=afterok:<job id> slurm_evaluate.sh merge
#      (or, once every task is done: anteumbler merge "$SWEEP_DIR"/shard-* --out report)
#
# Each task finds its slice in SLURM_ARRAY_TASK_ID / SLURM_ARRAY_TASK_MIN /
# SLURM_ARRAY_TASK_COUNT (no --shard needed). A preempted or requeued task restarts in the
# same folder and skips the units it had finished. SWEEP_DIR must be on a file system every
# node sees; EVAL_ARGS are evaluate's options (the same for every task, e.g. "--seed 7").
#SBATCH --job-name=anteumbler
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=anteumbler-%A_%a.out
set -euo pipefail

ANTEUMBLER=${ANTEUMBLER:-anteumbler}
SWEEP_DIR=${SWEEP_DIR:-$PWD/sweep}
EVAL_ARGS=${EVAL_ARGS:-}
REPORT_DIR=${REPORT_DIR:-$PWD/report}

if [[ "${1:-}" == "merge" ]]; then
    shopt -s nullglob
    shards=("$SWEEP_DIR"/shard-*)
    if (( ${#shards[@]} == 0 )); then
        echo "no shard folders in $SWEEP_DIR" >&2
        exit 1
    fi
    exec "$ANTEUMBLER" merge "${shards[@]}" --out "$REPORT_DIR"
fi

: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=1-N (see the top of this file)}"
# One rayon thread per allocated core.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2086 # EVAL_ARGS is a list of options
exec "$ANTEUMBLER" evaluate $EVAL_ARGS --out "$SWEEP_DIR/shard-$SLURM_ARRAY_TASK_ID"
