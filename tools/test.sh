#!/usr/bin/env bash
# Sets everything up, builds, and runs the whole test suite on the Vulkan device (lavapipe on a
# machine without a GPU) with the Khronos validation layer and synchronisation validation on.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/setup.sh
./tools/build.sh
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" "$@"
