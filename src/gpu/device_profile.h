#pragma once
// Device profiles: the limits and features of a real GPU family (or of a Khronos profile such as
// Android Baseline 2022), imposed on the device focustune runs on. With a profile the runtime
// presents the device as the profile says, so every size and kernel choice is made as it would be
// there: the device type (a GPU type takes the GPU kernels), every limit the code reads, and the
// features. Each value is the stricter of the profile and the real device, since nothing can make
// a device more capable. What a profile cannot change is its speed and its subgroup size
// (docs/portability.md#device-profiles).
//
// Profiles are JSON files in profiles/ (embedded in the build, so a name works anywhere) or any
// file in that format, each naming its public source:
//
//   { "name": "...", "description": "...", "source": "...", "deviceType": "VK_PHYSICAL_DEVICE_TYPE_...",
//     "limits": { "maxComputeSharedMemorySize": 16384, "maxComputeWorkGroupSize": [128, 128, 64], ... },
//     "deviceLocalHeapBytes": N, "features": { "shaderFloat16": false, ... },
//     "subgroup": { "subgroupSize": 16, "supportedStages": [...], "supportedOperations": [...] } }
#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gpu/device_info.h"

namespace focustune::gpu {

struct DeviceProfile {
  std::string name, description, source, notes;
  std::optional<VkPhysicalDeviceType> type;
  // Scalar limits by their Vulkan name; the three-element ones as NAME[0], NAME[1], NAME[2].
  std::map<std::string, uint64_t> limits;
  std::optional<uint64_t> device_local_bytes;
  std::map<std::string, bool> features;  // shaderFloat16, storageBuffer16BitAccess, ...
  std::optional<uint32_t> subgroup_size;  // what the profiled device uses: shown, not emulated
  std::optional<VkShaderStageFlags> subgroup_stages;
  std::optional<VkSubgroupFeatureFlags> subgroup_operations;
};

// The profiles shipped in profiles/, by name.
std::vector<std::string> shipped_profile_names();

// A shipped profile's name, or the path of a JSON file in the format above. Error(InvalidArgument)
// for an unknown name (listing the shipped ones), Error(Io) for an unreadable file, Error(Format)
// naming the file and the key for malformed JSON, unknown limits or features, or bad values.
DeviceProfile load_device_profile(const std::string& name_or_path);
DeviceProfile parse_device_profile(const std::string& json, const std::string& origin);

// The device as the profile presents it (see above); what the profile made stricter is listed in
// the result's limited_by_profile.
DeviceInfo apply_device_profile(const DeviceInfo& device, const DeviceProfile& profile);

// Every limit a profile may set, by Vulkan name, with this device's value: what `focustune
// devices` prints.
std::vector<std::pair<std::string, uint64_t>> device_limits(const DeviceInfo& device);

}  // namespace focustune::gpu
