#!/usr/bin/env bash
# Sets everything up, builds, and runs the main job. Until mapping lands this is: list the Vulkan
# devices, then run every GPU kernel once against its CPU reference on the chosen device.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/setup.sh
./tools/build.sh
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
"$BUILD_DIR"/focustune devices
"$BUILD_DIR"/focustune selfcheck
