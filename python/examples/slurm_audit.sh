#!/usr/bin/env bash
# A sharded `anteumbler audit` of several floors as one Slurm job array: task i audits
# shard (i mod N) + 1 of floor i / N, N shards per floor.
#
#   1. FLOORS="floor" (built-in) or FLOORS="a.gltf:a_aps.toml b.gltf:b_aps.toml ..."
#   2. sbatch --array=0-$(( FLOOR_COUNT * N - 1 )) slurm_audit.sh
#   3. sbatch --dependency=afterok:<job id> slurm_audit.sh merge
#
# A requeued task restarts in the same folder and skips the APs it had finished. WORK_DIR
# must be on a file system every node sees; AUDIT_ARGS are audit's options (the same for
# every task, e.g. "--seed 7 --flag-deg 8").
#SBATCH --job-name=anteumbler-audit
#SBATCH --cpus-per-task=2
#SBATCH --mem=4G
#SBATCH --time=01:00:00
#SBATCH --requeue
#SBATCH --output=anteumbler-audit-%A_%a.out
set -euo pipefail

ANTEUMBLER=${ANTEUMBLER:-anteumbler}
WORK_DIR=${WORK_DIR:-$PWD/audit-work}
REPORT_DIR=${REPORT_DIR:-$PWD/audit-reports}
AUDIT_ARGS=${AUDIT_ARGS:-}
N=${N:-4}
read -r -a floors <<< "${FLOORS:-floor}"

if [[ "${1:-}" == "merge" ]]; then
    for f in "${!floors[@]}"; do
        shopt -s nullglob
        shards=("$WORK_DIR/floor-$f"/shard-*)
        (( ${#shards[@]} > 0 )) || { echo "no shard folders for floor $f" >&2; exit 1; }
        "$ANTEUMBLER" merge "${shards[@]}" --out "$REPORT_DIR/floor-$f"
    done
    exit 0
fi

: "${SLURM_ARRAY_TASK_ID:?submit with sbatch --array=0-M (see the top of this file)}"
f=$(( SLURM_ARRAY_TASK_ID / N ))
k=$(( SLURM_ARRAY_TASK_ID % N + 1 ))
(( f < ${#floors[@]} )) || { echo "task $SLURM_ARRAY_TASK_ID: no floor $f" >&2; exit 1; }
spec=${floors[$f]}
if [[ "$spec" == *:* ]]; then
    building=(--scene "${spec%%:*}" --aps "${spec#*:}")
else
    building=(--scenario "$spec")
fi
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
# shellcheck disable=SC2086 # AUDIT_ARGS is a list of options
exec "$ANTEUMBLER" audit "${building[@]}" $AUDIT_ARGS --shard "$k/$N" \
    --out "$WORK_DIR/floor-$f/shard-$k"
