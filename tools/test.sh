#!/usr/bin/env bash
# Sets everything up, builds, and runs the whole test suite on the Vulkan device (lavapipe on a
# machine without a GPU) with the Khronos validation layer and synchronisation validation on.
set -euo pipefail
cd "$(dirname "$0")/.."
./tools/setup.sh
./tools/build.sh
BUILD_DIR=${FOCUSTUNE_BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" "$@"
# The end-to-end cases again with lavapipe presented as a phone and as a desktop GPU (device
# profiles, docs/portability.md#device-profiles): the GPU kernel paths, the 4-storage-buffer and
# 16 KiB limits and the fp32 fallback run end to end, with validation on. About 6 minutes each
# on 2 cores. FOCUSTUNE_TEST_PROFILES="" skips them; other names run those profiles instead.
PROFILE_CASES='MapSyntheticTest|TinyMapTest|RedkitchenEndToEnd.WholeScene|CApi.ExampleLocalizes|Cli.Selfcheck'
for profile in ${FOCUSTUNE_TEST_PROFILES-android-baseline-2022 nvidia-desktop}; do
  echo "== end-to-end cases under device profile $profile"
  FOCUSTUNE_DEVICE_PROFILE=$profile ctest --test-dir "$BUILD_DIR" --output-on-failure -j"$(nproc)" \
    -R "$PROFILE_CASES" -E 'EveryShippedProfile'
done
# A smoke run of every file reader's libFuzzer target (ASan + UBSan), seconds each with a fixed
# seed; tools/fuzz.sh with a longer time is the real fuzzing. FUZZ_SMOKE_SECONDS=0 skips it.
SMOKE=${FUZZ_SMOKE_SECONDS:-10}
if [ "$SMOKE" -gt 0 ]; then
  FUZZ_SEED=${FUZZ_SEED:-1} ./tools/fuzz.sh "$SMOKE"
fi
