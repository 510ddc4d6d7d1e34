#pragma once
// The Vulkan context: one instance, one device, one compute queue, and what hangs off them
// (memory, pipelines, validation, profiling, hazard state). Not thread-safe: one thread drives a
// Context, as one thread drives a GPU queue.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "gpu/device_info.h"
#include "gpu/hazards.h"
#include "gpu/memory.h"
#include "gpu/pipeline.h"
#include "gpu/profiler.h"

namespace focustune::gpu {

struct ContextOptions {
  // Device selector: empty = $FOCUSTUNE_DEVICE, and when that is unset the best device by type
  // (discrete > integrated > virtual > CPU). A decimal index or a substring of the device name.
  std::string device;
  // Khronos validation layer; also turned on by $FOCUSTUNE_VALIDATION=1 (or =sync).
  bool validation = false;
  // Synchronization validation on top of it (implies validation); $FOCUSTUNE_VALIDATION=sync.
  bool sync_validation = false;
  // Per-kernel GPU timestamps (read back with profiler()); $FOCUSTUNE_PROFILE=1.
  bool profile = false;
  // Always upload and download through staging buffers, even where device memory is mapped
  // directly: exercises the discrete-GPU path on unified-memory devices (tests).
  bool force_staging = false;
  // A Stream submits (and waits) after this many dispatches: long submits cause device loss on
  // mobile GPUs, and bounded submits bound descriptor and query memory.
  uint32_t max_dispatches_per_submit = 256;
  // GPU memory focustune may reserve, in bytes; 0 = no limit of ours (the driver's heap is).
  // Leaves room for the renderer of an embedding app, and makes out-of-memory paths testable on
  // any machine. Also $FOCUSTUNE_MEMORY_LIMIT ("512M", "2G").
  uint64_t memory_limit = 0;
  // A device profile (device_profile.h) to present the device as: a shipped profile's name or the
  // path of a profile JSON file; empty = $FOCUSTUNE_DEVICE_PROFILE, else none.
  std::string device_profile;
  // Device features to treat as absent although the driver has them, comma-separated:
  // "storage16" (16-bit storage buffers), "float16" (fp16 arithmetic), "subgroups", "texels"
  // (uniform texel buffers of R32F, R16F, RGBA32F and RGBA16F). Runs the
  // fallback paths of weaker devices anywhere; also $FOCUSTUNE_DISABLE_FEATURES.
  std::string disable_features;
  // Fault injection for tests of the device-loss path: the N-th submit (1-based) reports
  // VK_ERROR_DEVICE_LOST as a driver would; 0 = never. Also $FOCUSTUNE_INJECT_DEVICE_LOST=N.
  uint32_t inject_device_lost_at_submit = 0;
  // A folder where the driver's pipeline cache persists between runs (gpu/pipeline_cache_file.h;
  // the CLI passes default_pipeline_cache_dir() unless $FOCUSTUNE_PIPELINE_CACHE is set);
  // "" = $FOCUSTUNE_PIPELINE_CACHE (a folder, or "off"), and when that is unset none: the cache
  // lives in memory only.
  std::string pipeline_cache_dir;
};

// Instance-level helpers, usable without creating a device (focustune devices).
std::vector<DeviceInfo> list_devices();

class Context {
 public:
  explicit Context(const ContextOptions& options = {});
  ~Context();
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  const DeviceInfo& info() const { return info_; }
  const ContextOptions& options() const { return options_; }
  VkDevice device() const { return device_; }
  VkQueue queue() const { return queue_; }
  VkCommandPool command_pool() const { return command_pool_; }

  MemoryAllocator& memory() { return *memory_; }
  // The bytes this context may reserve in all: the memory limit when one is set, else the
  // largest device-local heap.
  uint64_t usable_memory() const;
  PipelineCache& pipelines() { return *pipelines_; }
  Profiler& profiler() { return profiler_; }
  HazardTracker& hazards() { return hazards_; }

  Buffer create_buffer(VkDeviceSize bytes, const std::string& name) {
    return memory_->create_buffer(bytes, MemoryUsage::Device, name);
  }
  const Pipeline& pipeline(const PipelineDesc& desc) { return pipelines_->get(desc); }

  // Synchronous transfers between host memory and a buffer: a plain memcpy where the buffer is
  // mapped (unified memory) and staging is not forced, else a staging buffer and a copy submit.
  // Every Stream that touched the buffer must have been submitted.
  void upload(Buffer& dst, const void* src, VkDeviceSize bytes, VkDeviceSize dst_offset = 0);
  void download(const Buffer& src, void* dst, VkDeviceSize bytes, VkDeviceSize src_offset = 0);

  // Submits one recorded command buffer and waits on its fence, however long the submit takes
  // (see context.cpp). Maps a lost device to Error(DeviceLost).
  void submit_and_wait(VkCommandBuffer cb);

  // Validation messages (warnings and errors) seen since creation or the last clear.
  bool validation_enabled() const { return validation_; }
  size_t validation_message_count() const;
  std::vector<std::string> validation_messages() const;
  void clear_validation_messages();

 private:
  static VKAPI_ATTR VkBool32 VKAPI_CALL debug_callback(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                                       VkDebugUtilsMessageTypeFlagsEXT types,
                                                       const VkDebugUtilsMessengerCallbackDataEXT* data,
                                                       void* user);
  void destroy();

  ContextOptions options_;
  bool validation_ = false;
  VkInstance instance_ = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger_ = VK_NULL_HANDLE;
  VkPhysicalDevice physical_ = VK_NULL_HANDLE;
  DeviceInfo info_;
  VkDevice device_ = VK_NULL_HANDLE;
  VkQueue queue_ = VK_NULL_HANDLE;
  VkCommandPool command_pool_ = VK_NULL_HANDLE;
  VkFence fence_ = VK_NULL_HANDLE;
  uint64_t submits_ = 0;
  std::unique_ptr<MemoryAllocator> memory_;
  std::unique_ptr<PipelineCache> pipelines_;
  Profiler profiler_;
  HazardTracker hazards_;
  mutable std::mutex messages_mutex_;  // the layer may call back from driver threads
  std::vector<std::string> messages_;
};

}  // namespace focustune::gpu
