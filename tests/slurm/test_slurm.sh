#!/usr/bin/env bash
# The Slurm recipe (tools/slurm/) on a real one-node Slurm started here (local_cluster.sh): a
# 4-cluster mapping of redkitchen's first 32 frames submitted as an array job plus a merge job
# must give, bit for bit, the map of one `focustune map --clusters 4` process; in the `requeue`
# case one array task is requeued mid-training (`scontrol requeue`: SIGTERM, then a new start)
# and must go on from its checkpoint, and the merged map must still be that same map.
#
#   tests/slurm/test_slurm.sh merge|requeue FOCUSTUNE SOURCE_DIR SHARED_DIR
#
# Exit 77 (ctest: skipped) where Slurm cannot start (not root, not installed) or the shared data
# is missing, saying so loudly. Every focustune run has the validation layer on; a message fails.
set -euo pipefail
case=$1 ft=$2 src=$3 shared=$4
skip() {
  echo "******** SKIPPED: $* ********"
  exit 77
}
data=$shared/data/7scenes_redkitchen
weights=$shared/weights/xfeat/xfeat.onnx
[ -d "$data/train" ] && [ -d "$data/sfm" ] && [ -f "$weights" ] || skip "SHARED DATA MISSING under $shared"

dir=$(mktemp -d /tmp/ft-slurm-XXXXXX)
cluster=$dir/slurm
finish() {
  rc=$?
  "$src/tools/slurm/local_cluster.sh" stop "$cluster" || true
  if [ $rc -ne 0 ] && [ $rc -ne 77 ]; then
    for f in "$dir"/work/*.log "$cluster"/log/slurmctld.log; do
      [ -f "$f" ] && { echo "---- $f"; tail -n 30 "$f"; }
    done
  fi
  rm -rf "$dir"
  exit $rc
}
trap finish EXIT
fail() {
  echo "FAILED: $*"
  exit 1
}

port=17100
[ "$case" = requeue ] && port=17110
set +e
started=$("$src/tools/slurm/local_cluster.sh" start "$cluster" "$port" 2>&1)
rc=$?
set -e
[ $rc -eq 77 ] && skip "$started"
[ $rc -eq 0 ] || fail "the local Slurm did not start: $started"
eval "$started"

# Small enough for CI; the requeue case trains longer, so that the requeue lands mid-training.
epochs=4
[ "$case" = requeue ] && epochs=60
settings=(--max-frames 32 --height 120 --radius 2.5 --buffer 8000 --samples-per-image 256 --batch 512
  --epochs "$epochs" --head-width 32 --clusters 4)
inputs=(--sfm "$data/sfm" --weights "$weights")
export FOCUSTUNE_VALIDATION=${FOCUSTUNE_VALIDATION:-sync}

"$ft" map "$data/train" "$dir/whole.map" "${settings[@]}" "${inputs[@]}" -q >"$dir/whole.log" 2>&1 ||
  fail "the one-process map failed: $(cat "$dir/whole.log")"

submitted=$(FOCUSTUNE=$ft FOCUSTUNE_GRES="" CHECKPOINT_EVERY=1 \
  "$src/tools/slurm/submit.sh" "$dir/work" "$data/train" "$dir/merged.map" "${settings[@]}" "${inputs[@]}")
echo "$submitted"
array=$(sed -n 's/.*array job \([0-9]*\),.*/\1/p' <<<"$submitted")
merge=$(sed -n 's/.*merge job \([0-9]*\) .*/\1/p' <<<"$submitted")
[ -n "$array" ] && [ -n "$merge" ] || fail "no job ids in: $submitted"

job_state() { scontrol show job "$1" 2>/dev/null | sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' | head -n 1; }

if [ "$case" = requeue ]; then
  # Task 1 mid-training: its checkpoint exists and its part does not yet.
  for _ in $(seq 1200); do
    [ -f "$dir/work/part_1.ckpt" ] && [ ! -f "$dir/work/part_1.map" ] && break
    [ -f "$dir/work/part_1.map" ] && fail "task 1 finished before it could be requeued (train longer)"
    sleep 0.25
  done
  [ -f "$dir/work/part_1.ckpt" ] || fail "task 1 never wrote a checkpoint"
  scontrol requeue "${array}_1"
  echo "requeued ${array}_1 mid-training"
  # A requeued job waits about two minutes before it may start again; no need to here.
  for _ in $(seq 100); do
    [ "$(job_state "${array}_1")" = PENDING ] && break
    sleep 0.2
  done
  scontrol update jobid="${array}_1" StartTime=now
fi

for _ in $(seq 1800); do
  state=$(job_state "$merge")
  case $state in
    COMPLETED) break ;;
    FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY) fail "the merge job ended $state" ;;
  esac
  if scontrol show job "$merge" | grep -q DependencyNeverSatisfied; then fail "a mapping task failed"; fi
  sleep 0.5
done
[ "$state" = COMPLETED ] || fail "the merge job did not finish (state ${state:-unknown})"

if grep -l '\[vulkan ' "$dir"/work/*.log "$dir/whole.log"; then fail "validation messages (above files)"; fi
cmp "$dir/whole.map" "$dir/merged.map" || fail "the merged map differs from the one-process map"
echo "merged map = one-process map ($(stat -c %s "$dir/merged.map") bytes)"
if [ "$case" = requeue ]; then
  grep -q "going on from $dir/work/part_1.ckpt" "$dir/work/map_1.log" || fail "task 1 did not go on from its checkpoint"
  grep -q "start 2" "$dir/work/map_1.log" || fail "task 1 did not start a second time"
  grep "going on from" "$dir/work/map_1.log"
fi
echo PASSED
