#!/usr/bin/env bash
# Cross-builds focustune for aarch64 Linux (the runtime library, the command and the tests) with
# Debian's cross toolchain against an arm64 sysroot of Debian's own packages, then runs the arm64
# binaries under qemu-user-static on arm64 lavapipe: `devices`, `selfcheck`, a tiny map of real
# redkitchen frames and its localization through the command, and the synthetic-scene map test of
# the test suite with the validation layer on (issue 23, item 6). Exits non-zero on the first
# failed check; ends with a table of the build and run times.
#
#   tools/cross_arm64.sh            sysroot (once), build, checks
#
# The sysroot is extracted by mmdebstrap (no package scripts run, nothing of the host's changes:
# Debian's arm64 OpenCV cannot be installed beside the amd64 one through multiarch) into
# $FOCUSTUNE_ARM64_SYSROOT (default build-arm64/sysroot, about 1.2 GB); the build goes to
# $FOCUSTUNE_ARM64_BUILD_DIR (default build-arm64/build). Needs root or sudo for apt and mmdebstrap,
# and ../shared (or $FOCUSTUNE_SHARED) for the real frames and XFeat's weights.
set -euo pipefail
cd "$(dirname "$0")/.."
SYSROOT=$(realpath -m "${FOCUSTUNE_ARM64_SYSROOT:-build-arm64/sysroot}")
BUILD=$(realpath -m "${FOCUSTUNE_ARM64_BUILD_DIR:-build-arm64/build}")
SHARED=$(realpath -m "${FOCUSTUNE_SHARED:-../shared}")
SUDO=$([[ $(id -u) -eq 0 ]] || echo sudo)
declare -A SECONDS_OF
step() {  # step NAME COMMAND...: runs it and records its wall time
  local name=$1 t0=$SECONDS
  shift
  echo "== $name" >&2
  "$@"
  SECONDS_OF[$name]=$((SECONDS - t0))
}
die() { echo "cross_arm64.sh: $*" >&2; exit 1; }

host_packages() {
  local missing=()
  for p in crossbuild-essential-arm64 qemu-user-static mmdebstrap glslang-tools cmake file; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  ((${#missing[@]} == 0)) && return 0
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
}

# Debian bookworm's arm64 packages for what the build links (tools/setup.sh's list, arm64 side),
# plus lavapipe and the validation layer to run on.
SYSROOT_PACKAGES="libc6-dev,libstdc++-12-dev,libvulkan-dev,mesa-vulkan-drivers,vulkan-validationlayers,libopencv-dev,\
libprotobuf-dev,libonnx-dev,libzip-dev,libgtest-dev,libgmock-dev,libeigen3-dev,libglm-dev,nlohmann-json3-dev,libcli11-dev"
SYSROOT_MARK="$SYSROOT_PACKAGES; fixups 2"
make_sysroot() {
  [[ -f "$SYSROOT/.focustune-complete" && "$(cat "$SYSROOT/.focustune-complete")" == "$SYSROOT_MARK" ]] && return 0
  $SUDO rm -rf "$SYSROOT"
  mkdir -p "$(dirname "$SYSROOT")"
  $SUDO mmdebstrap --variant=extract --architectures=arm64 --include="$SYSROOT_PACKAGES" bookworm "$SYSROOT"
  # Absolute symbolic links (libm.so -> /lib/aarch64-linux-gnu/libm.so.6) would point into the
  # host: make them relative, inside the sysroot.
  local link target
  while IFS= read -r -d '' link; do
    target=$(readlink "$link")
    [[ "$target" == /* ]] || continue
    $SUDO ln -sfn "$(realpath -m --relative-to="$(dirname "$link")" "$SYSROOT$target")" "$link"
  done < <(find "$SYSROOT" -type l -print0)
  # The links update-alternatives would have made in the package scripts: BLAS and LAPACK, which
  # OpenCV's GDAL pulls in through armadillo.
  local lib=$SYSROOT/usr/lib/aarch64-linux-gnu alt
  for alt in blas/libblas.so.3 lapack/liblapack.so.3; do
    [[ -e "$lib/${alt##*/}" ]] || $SUDO ln -s "$alt" "$lib/${alt##*/}"
  done
  echo "$SYSROOT_MARK" | $SUDO tee "$SYSROOT/.focustune-complete" > /dev/null
}

configure_and_build() {
  mkdir -p "$BUILD"
  cat > "$BUILD/toolchain.cmake" <<EOF
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)
set(CMAKE_SYSROOT $SYSROOT)
set(CMAKE_FIND_ROOT_PATH $SYSROOT)
# Programs (glslangValidator) are the host's; libraries, headers and packages the sysroot's.
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static;-L;$SYSROOT)
EOF
  PKG_CONFIG_SYSROOT_DIR="$SYSROOT" \
    PKG_CONFIG_LIBDIR="$SYSROOT/usr/lib/aarch64-linux-gnu/pkgconfig:$SYSROOT/usr/share/pkgconfig" \
    cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=Release -DCMAKE_TOOLCHAIN_FILE="$BUILD/toolchain.cmake" \
    -DFOCUSTUNE_BUILD_BENCHMARKS=OFF -DGLSLANG_VALIDATOR=/usr/bin/glslangValidator > "$BUILD/configure.log"
  # gtest_discover_tests would run the test binary at build time; the checks below run it instead.
  cmake --build "$BUILD" -j"$(nproc)" --target focustune_cli focustune_c focustune_tests
}

check_binaries() {
  local f
  for f in "$BUILD/focustune" "$BUILD/tests/focustune_tests" "$(find "$BUILD" -name 'libfocustune.so' | head -1)"; do
    [[ -f "$f" ]] || die "not built: $f"
    file -L "$f" | grep -q "ARM aarch64" || die "$f is not an aarch64 binary: $(file -L "$f")"
  done
  # The runtime library links what issue 23 allows on arm64 too.
  local lib needed
  lib=$(find "$BUILD" -name 'libfocustune.so' | head -1)
  needed=$(aarch64-linux-gnu-readelf -d "$lib" | sed -n 's/.*NEEDED.*\[\(.*\)\]/\1/p' | sort | tr '\n' ' ')
  for n in $needed; do
    [[ "$n" =~ ^(libvulkan\.so\.1|libstdc\+\+\.so\.6|libm\.so\.6|libgcc_s\.so\.1|libc\.so\.6|ld-linux-aarch64\.so\.1)$ ]] ||
      die "libfocustune.so (arm64) needs $n"
  done
  LIB_BYTES=$(stat -L -c %s "$lib")
}

# The arm64 binaries under qemu-user, on the sysroot's loader, lavapipe and validation layer.
on_arm64() {
  env QEMU_LD_PREFIX="$SYSROOT" VK_ICD_FILENAMES="$SYSROOT/usr/share/vulkan/icd.d/lvp_icd.aarch64.json" \
    VK_LAYER_PATH="$SYSROOT/usr/share/vulkan/explicit_layer.d" FOCUSTUNE_PIPELINE_CACHE=off \
    qemu-aarch64-static "$@"
}

run_devices() {
  local out
  out=$(on_arm64 "$BUILD/focustune" devices)
  echo "$out"
  grep -q "llvmpipe" <<< "$out" || die "arm64 lavapipe not listed by 'focustune devices'"
}

run_selfcheck() { on_arm64 "$BUILD/focustune" --validation selfcheck; }

# Ten real frames at 48 rows, one epoch of a 16-wide head: every stage of the real pipeline runs
# (JPEG decoding, ONNX weights, fill, training, map file, backbone, head, RANSAC), and the arm64
# map's statistics must match those of the x86-64 build (same settings, and its fp32 kernels as
# the arm64 quirk forces: FOCUSTUNE_DISABLE_FEATURES=storage16); on 2026-12-21 they were identical.
TINY="$BUILD/tiny"
TINY_ARGS=(--max-frames 10 --height 48 --buffer 4000 --samples-per-image 400 --batch 256 --epochs 1 --head-width 16)
run_tiny_map() {
  local scene="$SHARED/data/7scenes_redkitchen"
  [[ -d "$scene/train" && -f "$SHARED/weights/xfeat/xfeat.onnx" ]] || die "$scene or XFeat's weights not found (set FOCUSTUNE_SHARED)"
  rm -rf "$TINY" && mkdir -p "$TINY"
  on_arm64 "$BUILD/focustune" --shared "$SHARED" --validation map "$scene/train" "$TINY/arm64.map" --sfm "$scene/sfm" \
    "${TINY_ARGS[@]}" -q --json "$TINY/arm64.json"
  [[ -s "$TINY/arm64.map" ]] || die "no map written"
  on_arm64 "$BUILD/focustune" --validation localize "$TINY/arm64.map" "$scene/train/rgb/frame-000000.color.jpg" \
    --intrinsics 525,525,320,240 --json "$TINY/localize.json"
  grep -q '"camera_to_world"' "$TINY/localize.json" || die "localize wrote no pose: $(cat "$TINY/localize.json")"
  local native=${FOCUSTUNE_BUILD_DIR:-build}/focustune
  [[ -x "$native" ]] || ./tools/build.sh
  FOCUSTUNE_DISABLE_FEATURES=storage16 FOCUSTUNE_PIPELINE_CACHE=off "$native" --shared "$SHARED" map "$scene/train" \
    "$TINY/x86.map" --sfm "$scene/sfm" "${TINY_ARGS[@]}" -q --json "$TINY/x86.json"
  /usr/bin/python3 - "$TINY/arm64.json" "$TINY/x86.json" <<'PY' || die "the arm64 map differs from the x86-64 one"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for key in ("images", "visits", "instances", "iterations"):
    assert a[key] == b[key], f"{key}: arm64 {a[key]}, x86-64 {b[key]}"
for key, tol in (("allowed_cell_fraction", 1e-6), ("valid_fraction", 1e-6), ("first_loss", 1e-5), ("final_loss", 1e-5)):
    rel = abs(a[key] - b[key]) / max(abs(b[key]), 1e-12)
    assert rel <= tol, f"{key}: arm64 {a[key]}, x86-64 {b[key]} (relative {rel:.2g} > {tol})"
    print(f"  {key}: arm64 {a[key]:.6g}, x86-64 {b[key]:.6g} (relative {rel:.1e})")
PY
  # The arm64 map localized by the x86-64 build: the same pose and inliers as on arm64.
  FOCUSTUNE_DISABLE_FEATURES=storage16 FOCUSTUNE_PIPELINE_CACHE=off "$native" localize "$TINY/arm64.map" \
    "$scene/train/rgb/frame-000000.color.jpg" --intrinsics 525,525,320,240 --json "$TINY/localize_x86.json" > /dev/null
  /usr/bin/python3 - "$TINY/localize.json" "$TINY/localize_x86.json" <<'PY' || die "arm64 and x86-64 localize the frame differently"
import json, sys
a, b = (json.load(open(p))[0] for p in sys.argv[1:3])
assert a["inliers"] == b["inliers"], f"inliers: arm64 {a['inliers']}, x86-64 {b['inliers']}"
diff = max(abs(x - y) for ra, rb in zip(a["camera_to_world"], b["camera_to_world"]) for x, y in zip(ra, rb))
assert diff <= 1e-6, f"poses differ by {diff}"
print(f"  localize: {a['inliers']} inliers on both, poses within {diff:.1e}")
PY
}

run_synthetic_test() {
  on_arm64 "$BUILD/tests/focustune_tests" --gtest_filter='MapSyntheticTest.FocusHeadReprojectsHeldOutViews'
}

step "host packages" host_packages
step "arm64 sysroot" make_sysroot
step "cross build" configure_and_build
check_binaries
step "devices" run_devices
step "selfcheck" run_selfcheck
step "tiny map + localize" run_tiny_map
step "synthetic map test" run_synthetic_test

echo
echo "focustune $(git describe --always --dirty 2>/dev/null || echo unknown) for aarch64 (Debian cross gcc $(aarch64-linux-gnu-gcc -dumpversion)), run under $(qemu-aarch64-static --version | head -1) on $(nproc) cores"
echo "| step | seconds |"
echo "|---|---|"
for s in "host packages" "arm64 sysroot" "cross build" "devices" "selfcheck" "tiny map + localize" "synthetic map test"; do
  echo "| $s | ${SECONDS_OF[$s]} |"
done
echo "libfocustune.so (aarch64): $LIB_BYTES bytes"
echo "cross_arm64.sh: all checks passed"
