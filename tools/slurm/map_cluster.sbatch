#!/usr/bin/env bash
# One array task per cluster of a plan (`focustune plan`): task I maps cluster I alone into
# WORK/part_I.map. Its training progress is kept in WORK/part_I.ckpt on the shared filesystem, so
# a task that is preempted, requeued or whose node fails goes on where it stopped when Slurm
# starts it again, and writes the same part as an uninterrupted run. tools/slurm/submit.sh
# submits it with --array=0-(N-1) and the merge after it; README "Slurm" has the whole recipe.
#
#   sbatch --array=0-3 [--gres=gpu:1] tools/slurm/map_cluster.sbatch PLAN SCENE/train WORK [--sfm M --weights W]
#
# $FOCUSTUNE names the focustune command (default: focustune on PATH); $CHECKPOINT_EVERY the
# seconds of training between checkpoints (default 60).
#SBATCH --job-name=focustune-map
#SBATCH --requeue
#SBATCH --open-mode=append
#SBATCH --cpus-per-task=1
# SIGTERM to this script two minutes before the time limit: focustune writes its checkpoint.
#SBATCH --signal=B:TERM@120
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: sbatch --array=0-(N-1) $0 PLAN SCENE WORK [--sfm MODEL --weights FILE]" >&2; exit 2; }
plan=$1 scene=$2 work=$3
shift 3
i=${SLURM_ARRAY_TASK_ID:?"map_cluster.sbatch: run it as an array job (sbatch --array=0-(N-1))"}
part="$work/part_$i.map"
echo "focustune map: cluster $i of $plan on $(hostname), start $((${SLURM_RESTART_COUNT:-0} + 1)), $(date -Is)"
if [ -f "$part" ]; then
  echo "focustune map: $part is already there (written atomically, so whole); nothing to do"
  exit 0
fi
# focustune in the background, so that this shell can hand Slurm's SIGTERM (a requeue, a
# preemption, the time limit) on to it: it stops at the next iteration and keeps its progress.
"${FOCUSTUNE:-focustune}" map "$scene" "$part" --plan "$plan" --cluster "$i" --checkpoint "$work/part_$i.ckpt" \
  --checkpoint-every "${CHECKPOINT_EVERY:-60}" "$@" &
child=$!
trap 'kill -TERM "$child" 2>/dev/null || true' TERM INT
set +e
wait "$child"
rc=$?
# A trapped signal ends the first wait early; the second one waits for focustune to finish.
if kill -0 "$child" 2>/dev/null; then wait "$child"; rc=$?; fi
exit $rc
