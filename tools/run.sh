#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job on the shared redkitchen scene: list the
# Vulkan devices, self-check every kernel, map train/ with FocusTune sampling and evaluate the map
# on test/, then evaluate ACE's own reference head on the first test frames (a check of inference
# and RANSAC that does not depend on our training).
#
# The default budget is small so that it finishes in minutes on a CPU driver (lavapipe); it is far
# below what localizes well. FOCUSTUNE_RUN_MAP_ARGS overrides the mapping options (e.g. the paper's
# budget on a real GPU: "--height 480 --buffer 8000000 --epochs 16"), FOCUSTUNE_RUN_EVAL_LIMIT the
# number of test frames (0: all 300).
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/setup.sh
./tools/build.sh
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
SHARED=${FOCUSTUNE_SHARED:-../shared}
FT="$BUILD_DIR/focustune --shared $SHARED"
SCENE="$SHARED/data/7scenes_redkitchen"
MAP_ARGS=${FOCUSTUNE_RUN_MAP_ARGS:---height 240 --radius 2.5 --buffer 50000 --samples-per-image 512 --epochs 2 --batch 2048}
LIMIT=${FOCUSTUNE_RUN_EVAL_LIMIT:-30}
OUT="$BUILD_DIR/run"
mkdir -p "$OUT"

$FT devices
$FT selfcheck
if [[ ! -d "$SCENE/train" ]]; then
  echo "run.sh: $SCENE not found (set FOCUSTUNE_SHARED); stopping after the self-check" >&2
  exit 0
fi
# shellcheck disable=SC2086
$FT map "$SCENE/train" "$OUT/redkitchen.map" --sfm "$SCENE/sfm" $MAP_ARGS --json "$OUT/map_stats.json"
$FT info "$OUT/redkitchen.map"
$FT eval "$OUT/redkitchen.map" "$SCENE/test" --limit "$LIMIT" --out "$OUT/poses_test.txt" --json "$OUT/eval.json"
$FT eval --ace-head "$SHARED/reference/ace-xfeat-uniform/head.pt" "$SCENE/test" --limit 10 --json "$OUT/eval_ace_head.json"
echo "run.sh: outputs in $OUT"
