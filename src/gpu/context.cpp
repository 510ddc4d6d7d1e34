#include "gpu/context.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "common/byte_size.h"
#include "common/error.h"
#include "gpu/device_profile.h"
#include "gpu/pipeline_cache_file.h"
#include "gpu/stream.h"
#include "gpu/vk_check.h"

namespace focustune::gpu {

namespace {

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? std::string(v) : std::string();
}

bool has_instance_layer(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceLayerProperties(&n, nullptr);
  std::vector<VkLayerProperties> layers(n);
  vkEnumerateInstanceLayerProperties(&n, layers.data());
  for (const auto& l : layers)
    if (std::strcmp(l.layerName, name) == 0) return true;
  return false;
}

bool has_instance_extension(const char* name) {
  uint32_t n = 0;
  vkEnumerateInstanceExtensionProperties(nullptr, &n, nullptr);
  std::vector<VkExtensionProperties> exts(n);
  vkEnumerateInstanceExtensionProperties(nullptr, &n, exts.data());
  for (const auto& e : exts)
    if (std::strcmp(e.extensionName, name) == 0) return true;
  return false;
}

struct InstanceConfig {
  bool validation = false;
  bool sync_validation = false;
};

VkInstance create_instance(const InstanceConfig& cfg, const VkDebugUtilsMessengerCreateInfoEXT* messenger) {
  VkApplicationInfo app{VK_STRUCTURE_TYPE_APPLICATION_INFO};
  app.pApplicationName = "focustune";
  app.pEngineName = "focustune";
  app.apiVersion = VK_API_VERSION_1_1;

  std::vector<const char*> layers, extensions;
  if (cfg.validation) {
    if (!has_instance_layer(kValidationLayer))
      fail(ErrorCode::Unsupported,
           "validation was requested but the Khronos validation layer is not installed "
           "(Debian: apt-get install vulkan-validationlayers)");
    layers.push_back(kValidationLayer);
    extensions.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  VkInstanceCreateInfo ci{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
  // MoltenVK and other portability drivers only enumerate with this flag.
  if (has_instance_extension(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
    extensions.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    ci.flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
  ci.ppEnabledExtensionNames = extensions.data();

  VkValidationFeatureEnableEXT sync = VK_VALIDATION_FEATURE_ENABLE_SYNCHRONIZATION_VALIDATION_EXT;
  VkValidationFeaturesEXT features{VK_STRUCTURE_TYPE_VALIDATION_FEATURES_EXT};
  features.enabledValidationFeatureCount = 1;
  features.pEnabledValidationFeatures = &sync;
  if (cfg.validation && messenger) {
    // Chained so that messages from vkCreateInstance itself are caught too.
    ci.pNext = messenger;
    if (cfg.sync_validation) {
      features.pNext = const_cast<VkDebugUtilsMessengerCreateInfoEXT*>(messenger);
      ci.pNext = &features;
    }
  }
  VkInstance instance = VK_NULL_HANDLE;
  VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r == VK_ERROR_INCOMPATIBLE_DRIVER || r == VK_ERROR_INITIALIZATION_FAILED)
    fail(ErrorCode::NoDevice,
         "no Vulkan driver is available (vkCreateInstance: " + std::string(vk_result_name(r)) +
             "); install one, e.g. Debian's mesa-vulkan-drivers for the lavapipe software device");
  FT_VK(r);
  return instance;
}

// Before the device is created, so the features are not enabled either: a kernel that used one
// anyway would be reported by the validation layer.
void disable_features(DeviceInfo& info, const std::string& list) {
  size_t start = 0;
  while (start < list.size()) {
    size_t end = list.find(',', start);
    if (end == std::string::npos) end = list.size();
    const std::string name = list.substr(start, end - start);
    if (name == "storage16") info.storage_16bit = false;
    else if (name == "float16") info.float16_arithmetic = false;
    else if (name == "subgroups") info.subgroup_operations = 0;
    else if (name == "texels") info.uniform_texel_floats = false;
    else if (!name.empty())
      fail(ErrorCode::InvalidArgument, "FOCUSTUNE_DISABLE_FEATURES: unknown feature '" + name +
                                           "' (known: storage16, float16, subgroups, texels)");
    start = end + 1;
  }
}

}  // namespace

std::vector<DeviceInfo> list_devices() {
  VkInstance instance = create_instance({}, nullptr);
  try {
    auto devices = query_devices(instance);
    vkDestroyInstance(instance, nullptr);
    return devices;
  } catch (...) {
    vkDestroyInstance(instance, nullptr);
    throw;
  }
}

VKAPI_ATTR VkBool32 VKAPI_CALL Context::debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                       VkDebugUtilsMessageTypeFlagsEXT,
                                                       const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                       void* user) {
  auto* self = static_cast<Context*>(user);
  const char* level = (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
  std::string msg = std::string("[vulkan ") + level + "] " + (data && data->pMessage ? data->pMessage : "");
  std::fprintf(stderr, "%s\n", msg.c_str());
  std::lock_guard<std::mutex> lock(self->messages_mutex_);
  self->messages_.push_back(std::move(msg));
  return VK_FALSE;
}

Context::Context(const ContextOptions& options) : options_(options) {
  const std::string env_validation = env("FOCUSTUNE_VALIDATION");
  if (env_validation == "1" || env_validation == "on") options_.validation = true;
  if (env_validation == "sync") options_.sync_validation = true;
  if (options_.sync_validation) options_.validation = true;
  if (env("FOCUSTUNE_PROFILE") == "1") options_.profile = true;
  if (options_.device.empty()) options_.device = env("FOCUSTUNE_DEVICE");
  if (!options_.memory_limit && !env("FOCUSTUNE_MEMORY_LIMIT").empty())
    options_.memory_limit = parse_byte_size(env("FOCUSTUNE_MEMORY_LIMIT"), "FOCUSTUNE_MEMORY_LIMIT");
  if (options_.disable_features.empty()) options_.disable_features = env("FOCUSTUNE_DISABLE_FEATURES");
  if (options_.device_profile.empty()) options_.device_profile = env("FOCUSTUNE_DEVICE_PROFILE");
  if (!options_.inject_device_lost_at_submit && !env("FOCUSTUNE_INJECT_DEVICE_LOST").empty())
    options_.inject_device_lost_at_submit = uint32_t(std::strtoul(env("FOCUSTUNE_INJECT_DEVICE_LOST").c_str(), nullptr, 10));
  if (options_.pipeline_cache_dir.empty()) options_.pipeline_cache_dir = env("FOCUSTUNE_PIPELINE_CACHE");
  if (options_.pipeline_cache_dir == "off") options_.pipeline_cache_dir.clear();
  validation_ = options_.validation;

  VkDebugUtilsMessengerCreateInfoEXT mi{VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT};
  mi.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  mi.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT | VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                   VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  mi.pfnUserCallback = &Context::debug_callback;
  mi.pUserData = this;

  instance_ = create_instance({options_.validation, options_.sync_validation}, &mi);
  try {
    if (validation_) {
      auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
          vkGetInstanceProcAddr(instance_, "vkCreateDebugUtilsMessengerEXT"));
      if (!create) fail(ErrorCode::Unsupported, "VK_EXT_debug_utils is not available");
      FT_VK(create(instance_, &mi, nullptr, &messenger_));
    }

    const auto devices = query_devices(instance_);
    info_ = select_device(devices, options_.device);
    // Before the device is created, like the features below: what a profile takes away is never
    // enabled, so a kernel that used it anyway would be reported by the validation layer.
    if (!options_.device_profile.empty())
      info_ = apply_device_profile(info_, load_device_profile(options_.device_profile));
    disable_features(info_, options_.disable_features);
    uint32_t n = 0;
    FT_VK(vkEnumeratePhysicalDevices(instance_, &n, nullptr));
    std::vector<VkPhysicalDevice> physical(n);
    FT_VK(vkEnumeratePhysicalDevices(instance_, &n, physical.data()));
    physical_ = physical.at(info_.index);

    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qi.queueFamilyIndex = info_.compute_queue_family;
    qi.queueCount = 1;
    qi.pQueuePriorities = &priority;

    // Only what we use: 16-bit storage (fp16 buffers) and fp16 arithmetic where offered.
    VkPhysicalDevice16BitStorageFeatures f16{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_16BIT_STORAGE_FEATURES};
    f16.storageBuffer16BitAccess = info_.storage_16bit ? VK_TRUE : VK_FALSE;
    VkPhysicalDeviceShaderFloat16Int8Features f16a{VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_SHADER_FLOAT16_INT8_FEATURES};
    f16a.shaderFloat16 = info_.float16_arithmetic ? VK_TRUE : VK_FALSE;
    std::vector<const char*> extensions;
    if (info_.float16_arithmetic) {
      f16.pNext = &f16a;
      if (info_.api_version < VK_API_VERSION_1_2) extensions.push_back(VK_KHR_SHADER_FLOAT16_INT8_EXTENSION_NAME);
    }
    VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    di.pNext = &f16;
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &qi;
    di.enabledExtensionCount = static_cast<uint32_t>(extensions.size());
    di.ppEnabledExtensionNames = extensions.data();
    FT_VK(vkCreateDevice(physical_, &di, nullptr, &device_));
    vkGetDeviceQueue(device_, info_.compute_queue_family, 0, &queue_);

    VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
    pi.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
    pi.queueFamilyIndex = info_.compute_queue_family;
    FT_VK(vkCreateCommandPool(device_, &pi, nullptr, &command_pool_));
    VkFenceCreateInfo fi{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    FT_VK(vkCreateFence(device_, &fi, nullptr, &fence_));

    memory_ = std::make_unique<MemoryAllocator>(physical_, device_, info_, options_.memory_limit);
    pipelines_ = std::make_unique<PipelineCache>(
        device_, info_, options_.pipeline_cache_dir.empty() ? "" : pipeline_cache_path(options_.pipeline_cache_dir, info_));
  } catch (...) {
    destroy();
    throw;
  }
}

Context::~Context() { destroy(); }

uint64_t Context::usable_memory() const {
  return options_.memory_limit ? options_.memory_limit : info_.device_local_bytes;
}

void Context::destroy() {
  if (device_) vkDeviceWaitIdle(device_);
  pipelines_.reset();
  memory_.reset();
  if (fence_) vkDestroyFence(device_, fence_, nullptr);
  if (command_pool_) vkDestroyCommandPool(device_, command_pool_, nullptr);
  if (device_) vkDestroyDevice(device_, nullptr);
  if (messenger_) {
    auto destroy = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance_, "vkDestroyDebugUtilsMessengerEXT"));
    if (destroy) destroy(instance_, messenger_, nullptr);
  }
  if (instance_) vkDestroyInstance(instance_, nullptr);
  fence_ = VK_NULL_HANDLE;
  command_pool_ = VK_NULL_HANDLE;
  device_ = VK_NULL_HANDLE;
  messenger_ = VK_NULL_HANDLE;
  instance_ = VK_NULL_HANDLE;
}

void Context::submit_and_wait(VkCommandBuffer cb) {
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cb;
  FT_VK(vkQueueSubmit(queue_, 1, &si, fence_));
  // No timeout of our own: a hung GPU is the driver's to detect (it returns VK_ERROR_DEVICE_LOST),
  // and on a CPU driver a submit has no bound to enforce, since lavapipe compiles each pipeline
  // with LLVM at its first dispatch, inside the submit. A cold Mesa shader cache made a map's first
  // training submit outlast the 120 s watchdog this used to have (two maps sharing the cores);
  // the error then unwound past a submit still running and freed memory its queue thread read
  // (a segfault, and the validation layer's VUID-vkDestroyDescriptorPool-descriptorPool-00303).
  VkResult r = vkWaitForFences(device_, 1, &fence_, VK_TRUE, UINT64_MAX);  // UINT64_MAX: no timeout
  if (++submits_ == options_.inject_device_lost_at_submit) r = VK_ERROR_DEVICE_LOST;
  if (r != VK_SUCCESS) throw_vk_error(r, "waiting for a submit (vkWaitForFences)", __FILE__, __LINE__);
  FT_VK(vkResetFences(device_, 1, &fence_));
}

static void check_range(const Buffer& b, VkDeviceSize offset, VkDeviceSize bytes, const char* what) {
  if (!b.valid()) fail(ErrorCode::InvalidArgument, std::string(what) + ": the buffer is empty");
  if (offset > b.size() || bytes > b.size() - offset)
    fail(ErrorCode::InvalidArgument, std::string(what) + " of " + std::to_string(bytes) + " bytes at offset " +
                                         std::to_string(offset) + " overruns buffer '" + b.name() + "' (" +
                                         std::to_string(b.size()) + " bytes)");
}

void Context::upload(Buffer& dst, const void* src, VkDeviceSize bytes, VkDeviceSize dst_offset) {
  check_range(dst, dst_offset, bytes, "upload");
  if (bytes == 0) return;
  if (dst.mapped() && !options_.force_staging) {
    std::memcpy(static_cast<char*>(dst.mapped()) + dst_offset, src, bytes);
    return;
  }
  Buffer staging = memory_->create_buffer(bytes, MemoryUsage::Staging, "staging upload");
  std::memcpy(staging.mapped(), src, bytes);
  Stream s(*this);
  s.copy({&staging, 0, bytes}, {&dst, dst_offset, bytes});
  s.submit();
}

void Context::download(const Buffer& src, void* dst, VkDeviceSize bytes, VkDeviceSize src_offset) {
  check_range(src, src_offset, bytes, "download");
  if (bytes == 0) return;
  if (src.mapped() && !options_.force_staging) {
    std::memcpy(dst, static_cast<const char*>(src.mapped()) + src_offset, bytes);
    return;
  }
  Buffer staging = memory_->create_buffer(bytes, MemoryUsage::Staging, "staging download");
  Stream s(*this);
  s.copy({&src, src_offset, bytes}, {&staging, 0, bytes});
  s.submit();
  std::memcpy(dst, staging.mapped(), bytes);
}

size_t Context::validation_message_count() const {
  std::lock_guard<std::mutex> lock(messages_mutex_);
  return messages_.size();
}

std::vector<std::string> Context::validation_messages() const {
  std::lock_guard<std::mutex> lock(messages_mutex_);
  return messages_;
}

void Context::clear_validation_messages() {
  std::lock_guard<std::mutex> lock(messages_mutex_);
  messages_.clear();
}

}  // namespace focustune::gpu
