#!/usr/bin/env bash
# Installs everything focustune needs to build, test and benchmark on Debian 12 (bookworm).
# Runs apt-get only when a package is missing; uses sudo when not run as root.
set -euo pipefail

PACKAGES=(
  build-essential cmake git pkg-config
  libvulkan-dev mesa-vulkan-drivers vulkan-validationlayers vulkan-tools
  glslang-tools spirv-tools
  libeigen3-dev libopencv-dev libglm-dev
  libcli11-dev libonnx-dev libprotobuf-dev libzip-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev libopenblas-dev
  python3-torch python3-onnx python3-numpy python3-pil python3-dev pybind11-dev python3-pytest
  clang-14 libclang-rt-14-dev
  slurmctld slurmd slurm-client munge
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup: run as root or install sudo" >&2; exit 1; }
  SUDO=sudo
fi
echo "setup: installing ${missing[*]}"
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
