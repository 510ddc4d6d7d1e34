#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job. Until mapping lands this is: list the Vulkan
# devices, run every GPU kernel once against its CPU reference on the chosen device, and compute
# XFeat descriptors of a redkitchen frame (written to build/frame-000100.xfeat.npy).
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/setup.sh
./tools/build.sh
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
SHARED=${FOCUSTUNE_SHARED:-../shared}
"$BUILD_DIR"/focustune devices
"$BUILD_DIR"/focustune selfcheck
FRAME="$SHARED/data/7scenes_redkitchen/test/rgb/frame-000100.color.jpg"
if [[ -f "$FRAME" ]]; then
  "$BUILD_DIR"/focustune --shared "$SHARED" features "$FRAME" --out "$BUILD_DIR"/frame-000100.xfeat.npy
else
  echo "run.sh: $FRAME not found (set FOCUSTUNE_SHARED); skipped the features step" >&2
fi
