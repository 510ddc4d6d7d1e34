#pragma once
// What a physical device offers, read once; the rest of focustune sizes work from these numbers,
// never from assumptions about a particular GPU (docs/portability.md).
#include <vulkan/vulkan.h>

#include <cstdint>
#include <string>
#include <vector>

namespace focustune::gpu {

struct DeviceInfo {
  uint32_t index = 0;  // position in vkEnumeratePhysicalDevices
  std::string name;
  VkPhysicalDeviceType type = VK_PHYSICAL_DEVICE_TYPE_OTHER;
  uint32_t api_version = 0;
  uint32_t vendor_id = 0;
  uint32_t device_id = 0;
  std::string driver_name;  // from VkPhysicalDeviceDriverProperties when available
  std::string driver_info;
  uint32_t driver_version = 0;
  // The driver's key for pipeline cache data: data from another UUID is not for this driver.
  uint8_t pipeline_cache_uuid[VK_UUID_SIZE] = {};

  uint32_t max_shared_memory = 0;        // maxComputeSharedMemorySize (bytes)
  uint32_t max_workgroup_invocations = 0;
  uint32_t max_workgroup_size[3] = {0, 0, 0};
  uint32_t max_workgroup_count[3] = {0, 0, 0};
  uint64_t max_storage_buffer_range = 0;
  uint64_t max_memory_allocation_size = 0;
  uint32_t max_memory_allocation_count = 0;
  uint32_t max_push_constants_size = 0;
  uint32_t max_bound_descriptor_sets = 0;
  // Descriptors a compute stage (and one set) may use: a kernel's storage buffers, and its uniform
  // texel buffers, which count as sampled images. Vulkan's minimum for storage buffers is 4.
  uint32_t max_per_stage_storage_buffers = 0;
  uint32_t max_per_stage_uniform_buffers = 0;
  uint32_t max_per_stage_sampled_images = 0;
  uint32_t max_per_stage_resources = 0;
  uint32_t max_descriptor_set_storage_buffers = 0;
  uint32_t max_descriptor_set_sampled_images = 0;
  uint64_t max_uniform_buffer_range = 0;
  uint64_t min_uniform_buffer_offset_alignment = 0;
  uint64_t min_storage_buffer_offset_alignment = 0;
  uint32_t max_texel_buffer_elements = 0;
  uint64_t min_texel_buffer_offset_alignment = 0;
  // Uniform texel buffers of R32F, R16F, RGBA32F and RGBA16F (required by the spec; checked anyway).
  bool uniform_texel_floats = false;
  uint64_t non_coherent_atom_size = 0;
  uint64_t device_local_bytes = 0;  // largest device-local heap

  uint32_t subgroup_size = 0;      // 0 when the driver does not say
  uint32_t min_subgroup_size = 0;  // from subgroup size control, 0 when unsupported
  uint32_t max_subgroup_size = 0;
  bool subgroup_size_control = false;
  VkSubgroupFeatureFlags subgroup_operations = 0;  // supported in compute shaders, 0 when not

  bool storage_16bit = false;  // storageBuffer16BitAccess: fp16 storage in buffers
  bool float16_arithmetic = false;  // shaderFloat16
  bool storage_8bit = false;

  bool timestamps = false;  // compute queue can write timestamps
  float timestamp_period_ns = 0.0f;
  uint32_t timestamp_valid_bits = 0;
  uint32_t compute_queue_family = 0;

  // Set when a device profile (device_profile.h) presents this device as another: its name, its
  // source, and the limits and features it made stricter than the real device's.
  std::string profile;
  std::string profile_source;
  std::vector<std::string> limited_by_profile;
  // What gpu/driver_quirks.h turned off on this driver, and why.
  std::vector<std::string> driver_quirks;

  // The name, and the profile it is presented as: for messages about a limit.
  std::string display_name() const { return profile.empty() ? name : name + " as profile '" + profile + "'"; }

  // Lower is preferred: discrete > integrated > virtual > CPU > other.
  int type_rank() const;
  const char* type_name() const;
};

// Reads every device the loader reports. Throws Error(NoDevice) when there is no loader, no
// driver, or no device with a compute queue.
std::vector<DeviceInfo> query_devices(VkInstance instance);

// Picks a device: `selector` is empty (best by type rank, then by order), a decimal index, or a
// case-insensitive substring of the name. Throws Error(NoDevice) naming the devices when nothing
// matches.
const DeviceInfo& select_device(const std::vector<DeviceInfo>& devices, const std::string& selector);

std::string format_api_version(uint32_t version);

}  // namespace focustune::gpu
