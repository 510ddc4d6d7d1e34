#!/usr/bin/env bash
# Regenerate the device profiles converted from Khronos Vulkan-Profiles files:
# profiles/{android-baseline-2022,nvidia-desktop,intel-integrated,apple-moltenvk}.json.
#
#   tools/device_profiles/regenerate.sh [VULKAN_PROFILES_GIT_DIR]
#
# The argument (or $VULKAN_PROFILES_REPO) is a clone of
# https://github.com/KhronosGroup/Vulkan-Profiles, bare or not; the files are read at its
# HEAD with `git show`, and each profile's "source" names that commit and the commit that
# last changed the file. mali-valhall.json and adreno-7xx.json are written by hand from
# Mesa's source, not by this script (tools/device_profiles/README.md).
set -euo pipefail

here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
repo=${1:-${VULKAN_PROFILES_REPO:-/work/.mirror/KhronosGroup+Vulkan-Profiles/repo}}
convert="$here/from_vulkan_profile.py"
head=$(git -C "$repo" rev-parse HEAD)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# source_of PATH: the text naming where PATH's values come from.
source_of() {
  local path=$1 last
  last=$(git -C "$repo" log -1 --format='%H, %cs' -- "$path")
  echo "KhronosGroup/Vulkan-Profiles, $path at commit $head (the file last changed in $last)"
}

# fetch PATH: the file at HEAD, in the temporary directory.
fetch() {
  local out="$tmp/$(basename "$1")"
  git -C "$repo" show "HEAD:$1" >"$out"
  echo "$out"
}

gpuinfo=profiles/LunarG/VP_LUNARG_desktop_baseline_2024

p=profiles/VP_ANDROID_baseline_2022.json
python3 "$convert" "$(fetch $p)" --output "$root/profiles/android-baseline-2022.json" \
  --name android-baseline-2022 \
  --description "Khronos' Android Baseline 2022 profile: the limits and features every device meeting it guarantees (a minimum, not a device)" \
  --source "$(source_of $p); profile {profile} version {version} ('{label}', api-version {api}, last history entry {date}), capability block 'baseline'" \
  --device-type VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU \
  --device-type-reason "the profile describes Android devices, whose GPUs are integrated in the SoC" \
  --profile-minimums \
  --notes "Every value is a requirement of the profile: a conforming device has at least these maxima and at most these alignments; real devices usually exceed them. The profile lists no VK_KHR_16bit_storage, VK_KHR_8bit_storage, VK_KHR_shader_float16_int8 or VK_EXT_subgroup_size_control."

p=$gpuinfo/vp_gpuinfo_nvidia_geforce_rtx_4070_551_61_0_0_windows_11.json
python3 "$convert" "$(fetch $p)" --output "$root/profiles/nvidia-desktop.json" \
  --name nvidia-desktop \
  --description "NVIDIA GeForce RTX 4070 (discrete desktop GPU) on NVIDIA's driver 551.61, Windows 11, as reported to vulkan.gpuinfo.org" \
  --source "$(source_of $p); gpuinfo export {profile}, report label '{label}', exported {date} from https://vulkan.gpuinfo.org" \
  --device-type VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU \
  --device-type-reason "the export's VkPhysicalDeviceProperties holds no deviceType; the GeForce RTX 4070 named in its label is a discrete add-in-board GPU" \
  --notes "One real device's report (driverName NVIDIA, driverInfo 551.61 in VkPhysicalDeviceDriverPropertiesKHR), not a minimum."

p=$gpuinfo/vp_gpuinfo_intel_r__uhd_graphics_620_0_404_2125_windows_10.json
python3 "$convert" "$(fetch $p)" --output "$root/profiles/intel-integrated.json" \
  --name intel-integrated \
  --description "Intel UHD Graphics 620 (integrated GPU) on Intel's Windows driver 0.404.2125, Windows 10, as reported to vulkan.gpuinfo.org" \
  --source "$(source_of $p); gpuinfo export {profile}, report label '{label}', exported {date} from https://vulkan.gpuinfo.org" \
  --device-type VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU \
  --device-type-reason "the export's VkPhysicalDeviceProperties holds no deviceType; the UHD Graphics 620 named in its label is the GPU integrated in Intel's processors" \
  --notes "One real device's report (driverID VK_DRIVER_ID_INTEL_PROPRIETARY_WINDOWS in VkPhysicalDeviceDriverPropertiesKHR), not a minimum."

p=$gpuinfo/vp_gpuinfo_apple_m1_0_2_2015_osx_14_3.json
python3 "$convert" "$(fetch $p)" --output "$root/profiles/apple-moltenvk.json" \
  --name apple-moltenvk \
  --description "Apple M1 GPU through MoltenVK (driver 0.2.2015, macOS 14.3), as reported to vulkan.gpuinfo.org" \
  --source "$(source_of $p); gpuinfo export {profile}, report label '{label}', exported {date} from https://vulkan.gpuinfo.org" \
  --device-type VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU \
  --device-type-reason "the export's VkPhysicalDeviceProperties holds no deviceType; the M1 named in its label is the GPU integrated in Apple's SoC" \
  --notes "One real device's report, not a minimum. The driver is MoltenVK: VkPhysicalDeviceDriverPropertiesKHR gives driverName MoltenVK, driverID VK_DRIVER_ID_MOLTENVK, driverInfo 1.2.7, conformanceVersion 0.0.0.0 (a Vulkan portability implementation, VK_KHR_portability_subset). The report is Vulkan 1.2 (api-version {api}), so size-control values come from VkPhysicalDeviceSubgroupSizeControlPropertiesEXT/FeaturesEXT. Both of the report's subgroup stage lists (they disagree, see below) include VK_SHADER_STAGE_COMPUTE_BIT, the only stage focustune's kernels use."

echo "wrote profiles/{android-baseline-2022,nvidia-desktop,intel-integrated,apple-moltenvk}.json from $repo at $head"
