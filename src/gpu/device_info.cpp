#include "gpu/device_info.h"

#include <algorithm>
#include <cctype>
#include <cstring>

#include "common/error.h"
#include "gpu/driver_quirks.h"
#include "gpu/vk_check.h"

namespace focustune::gpu {

int DeviceInfo::type_rank() const {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return 0;
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return 1;
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return 2;
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return 3;
    default: return 4;
  }
}

const char* DeviceInfo::type_name() const {
  switch (type) {
    case VK_PHYSICAL_DEVICE_TYPE_DISCRETE_GPU: return "discrete GPU";
    case VK_PHYSICAL_DEVICE_TYPE_INTEGRATED_GPU: return "integrated GPU";
    case VK_PHYSICAL_DEVICE_TYPE_VIRTUAL_GPU: return "virtual GPU";
    case VK_PHYSICAL_DEVICE_TYPE_CPU: return "CPU";
    default: return "other";
  }
}

std::string format_api_version(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) + "." +
         std::to_string(VK_API_VERSION_PATCH(v));
}

static bool has_extension(VkPhysicalDevice dev, const char* name) {
  uint32_t n = 0;
  vkEnumerateDeviceExtensionProperties(dev, nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateDeviceExtensionProperties(dev, nullptr, &n, exts.data());
  for (const auto& e : exts)
    if (std::string(e.extensionName) == name) return true;
  return false;
}

static DeviceInfo read_device(VkPhysicalDevice dev, uint32_t index) {
  DeviceInfo info;
  info.index = index;

  VkPhysicalDeviceProperties base{};
  vkGetPhysicalDeviceProperties(dev, &base);
  info.api_version = base.apiVersion;
  const bool v12 = base.apiVersion >= VK_API_VERSION_1_2;
  const bool size_control_ext = has_extension(dev, VK_EXT_SUBGROUP_SIZE_CONTROL_EXTENSION_NAME);

  VkPhysicalDeviceProperties2 props{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2};
  VkPhysicalDeviceSubgroupProperties subgroup{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_PROPERTIES};
  VkPhysicalDeviceSubgroupSizeControlPropertiesEXT size_control{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SUBGROUP_SIZE_CONTROL_PROPERTIES_EXT};
  VkPhysicalDeviceDriverProperties driver{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES};
  props.pNext = &subgroup;
  void** tail = &subgroup.pNext;
  if (size_control_ext) {
    *tail = &size_control;
    tail = &size_control.pNext;
  }
  if (v12 || has_extension(dev, VK_KHR_DRIVER_PROPERTIES_EXTENSION_NAME)) {
    *tail = &driver;
    tail = &driver.pNext;
  }
  vkGetPhysicalDeviceProperties2(dev, &props);

  const VkPhysicalDeviceLimits& lim = props.properties.limits;
  info.name = props.properties.deviceName;
  info.type = props.properties.deviceType;
  info.vendor_id = props.properties.vendorID;
  info.device_id = props.properties.deviceID;
  info.driver_name = driver.driverName;
  info.driver_info = driver.driverInfo;
  info.driver_version = props.properties.driverVersion;
  std::memcpy(info.pipeline_cache_uuid, props.properties.pipelineCacheUUID, VK_UUID_SIZE);
  info.max_shared_memory = lim.maxComputeSharedMemorySize;
  info.max_workgroup_invocations = lim.maxComputeWorkGroupInvocations;
  for (int i = 0; i < 3; ++i) {
    info.max_workgroup_size[i] = lim.maxComputeWorkGroupSize[i];
    info.max_workgroup_count[i] = lim.maxComputeWorkGroupCount[i];
  }
  info.max_storage_buffer_range = lim.maxStorageBufferRange;
  info.max_memory_allocation_count = lim.maxMemoryAllocationCount;
  info.max_push_constants_size = lim.maxPushConstantsSize;
  info.max_bound_descriptor_sets = lim.maxBoundDescriptorSets;
  info.max_per_stage_storage_buffers = lim.maxPerStageDescriptorStorageBuffers;
  info.max_per_stage_uniform_buffers = lim.maxPerStageDescriptorUniformBuffers;
  info.max_per_stage_sampled_images = lim.maxPerStageDescriptorSampledImages;
  info.max_per_stage_resources = lim.maxPerStageResources;
  info.max_descriptor_set_storage_buffers = lim.maxDescriptorSetStorageBuffers;
  info.max_descriptor_set_sampled_images = lim.maxDescriptorSetSampledImages;
  info.max_uniform_buffer_range = lim.maxUniformBufferRange;
  info.min_uniform_buffer_offset_alignment = lim.minUniformBufferOffsetAlignment;
  info.min_storage_buffer_offset_alignment = lim.minStorageBufferOffsetAlignment;
  info.max_texel_buffer_elements = lim.maxTexelBufferElements;
  info.min_texel_buffer_offset_alignment = lim.minTexelBufferOffsetAlignment;
  info.uniform_texel_floats = true;
  for (VkFormat f : {VK_FORMAT_R32_SFLOAT, VK_FORMAT_R16_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT,
                     VK_FORMAT_R16G16B16A16_SFLOAT}) {
    VkFormatProperties fp{};
    vkGetPhysicalDeviceFormatProperties(dev, f, &fp);
    if (!(fp.bufferFeatures & VK_FORMAT_FEATURE_UNIFORM_TEXEL_BUFFER_BIT)) info.uniform_texel_floats = false;
  }
  info.non_coherent_atom_size = lim.nonCoherentAtomSize;
  info.timestamp_period_ns = lim.timestampPeriod;
  info.subgroup_size = subgroup.subgroupSize;
  if (subgroup.supportedStages & VK_SHADER_STAGE_COMPUTE_BIT) info.subgroup_operations = subgroup.supportedOperations;
  if (size_control_ext) {
    info.subgroup_size_control = true;
    info.min_subgroup_size = size_control.minSubgroupSize;
    info.max_subgroup_size = size_control.maxSubgroupSize;
  }

  VkPhysicalDeviceMaintenance3Properties m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_MAINTENANCE_3_PROPERTIES};
  VkPhysicalDeviceProperties2 props_m3{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2, &m3, {}};
  vkGetPhysicalDeviceProperties2(dev, &props_m3);
  info.max_memory_allocation_size = m3.maxMemoryAllocationSize;

  VkPhysicalDevice16BitStorageFeatures f16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES};
  VkPhysicalDeviceShaderFloat16Int8Features f16arith{
      VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES};
  VkPhysicalDevice8BitStorageFeatures s8{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_8BIT_STORAGE_FEATURES};
  VkPhysicalDeviceFeatures2 features{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_FEATURES_2};
  features.pNext = &f16;
  tail = &f16.pNext;
  if (v12 || has_extension(dev, VK_KHR_SHADER_FLOAT16_INT8_EXTENSION_NAME)) {
    *tail = &f16arith;
    tail = &f16arith.pNext;
  }
  if (v12 || has_extension(dev, VK_KHR_8BIT_STORAGE_EXTENSION_NAME)) {
    *tail = &s8;
    tail = &s8.pNext;
  }
  vkGetPhysicalDeviceFeatures2(dev, &features);
  info.storage_16bit = f16.storageBuffer16BitAccess == VK_TRUE;
  info.float16_arithmetic = f16arith.shaderFloat16 == VK_TRUE;
  info.storage_8bit = s8.storageBuffer8BitAccess == VK_TRUE;

  VkPhysicalDeviceMemoryProperties mem{};
  vkGetPhysicalDeviceMemoryProperties(dev, &mem);
  for (uint32_t i = 0; i < mem.memoryHeapCount; ++i)
    if (mem.memoryHeaps[i].flags & VK_MEMORY_HEAP_DEVICE_LOCAL_BIT)
      info.device_local_bytes = std::max<uint64_t>(info.device_local_bytes, mem.memoryHeaps[i].size);

  uint32_t nq = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(dev, &nq, nullptr);
  std::vector<VkQueueFamilyProperties> queues(nq);
  vkGetPhysicalDeviceQueueFamilyProperties(dev, &nq, queues.data());
  // Prefer a compute-only family (async compute on desktop GPUs), else any with compute.
  int chosen = -1;
  for (uint32_t i = 0; i < nq; ++i)
    if ((queues[i].queueFlags & VK_QUEUE_COMPUTE_BIT) && !(queues[i].queueFlags & VK_QUEUE_GRAPHICS_BIT)) {
      chosen = static_cast<int>(i);
      break;
    }
  if (chosen < 0)
    for (uint32_t i = 0; i < nq; ++i)
      if (queues[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
        chosen = static_cast<int>(i);
        break;
      }
  if (chosen < 0) {
    info.compute_queue_family = UINT32_MAX;
  } else {
    info.compute_queue_family = static_cast<uint32_t>(chosen);
    info.timestamp_valid_bits = queues[chosen].timestampValidBits;
    info.timestamps = info.timestamp_valid_bits > 0 && info.timestamp_period_ns > 0.0f;
  }
  return info;
}

std::vector<DeviceInfo> query_devices(VkInstance instance) {
  uint32_t n = 0;
  FT_VK(vkEnumeratePhysicalDevices(instance, &n, nullptr));
  std::vector<VkPhysicalDevice> devs(n);
  FT_VK(vkEnumeratePhysicalDevices(instance, &n, devs.data()));
  std::vector<DeviceInfo> out;
  for (uint32_t i = 0; i < n; ++i) {
    DeviceInfo d = read_device(devs[i], i);
    if (d.compute_queue_family == UINT32_MAX) continue;
    if (d.api_version < VK_API_VERSION_1_1) continue;
    apply_driver_quirks(d, host_architecture());
    out.push_back(std::move(d));
  }
  if (out.empty())
    fail(ErrorCode::NoDevice,
         "no Vulkan 1.1 device with a compute queue was found (install a Vulkan driver, e.g. Debian's "
         "mesa-vulkan-drivers for the lavapipe software device)");
  return out;
}

static std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

const DeviceInfo& select_device(const std::vector<DeviceInfo>& devices, const std::string& selector) {
  if (devices.empty()) fail(ErrorCode::NoDevice, "no Vulkan device available");
  if (selector.empty()) {
    const DeviceInfo* best = &devices[0];
    for (const auto& d : devices)
      if (d.type_rank() < best->type_rank()) best = &d;
    return *best;
  }
  const bool numeric = std::all_of(selector.begin(), selector.end(), [](unsigned char c) { return std::isdigit(c); });
  for (const auto& d : devices) {
    if (numeric && std::to_string(d.index) == selector) return d;
    if (!numeric && lower(d.name).find(lower(selector)) != std::string::npos) return d;
  }
  std::string list;
  for (const auto& d : devices) list += "\n  " + std::to_string(d.index) + ": " + d.name;
  fail(ErrorCode::NoDevice, "no Vulkan device matches '" + selector + "'; available devices:" + list);
}

}  // namespace focustune::gpu
