#pragma once
// Compute pipelines from embedded SPIR-V. Work-group size and tiles are specialization constants
// (ggml, uVkCompute): ids 0, 1, 2 are local_size_x/y/z, ids 3... are the kernel's own constants.
// Everything is checked against the device limits and the shader's declared interface before
// vkCreateComputePipelines, so a mismatch fails loudly with a message instead of a driver crash.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "gpu/spirv_reflect.h"

namespace focustune::gpu {

struct DeviceInfo;

struct PipelineDesc {
  std::string shader;                     // variant name in the embedded registry
  uint32_t local_size[3] = {1, 1, 1};     // specialization ids 0, 1, 2
  std::vector<uint32_t> constants;        // specialization ids 3, 4, ...
  uint32_t shared_bytes = 0;              // workgroup memory used with these constants
  uint32_t bindings = 0;                  // buffers at set 0, bindings 0 .. bindings-1
  uint32_t push_constant_bytes = 0;       // must equal the shader's push-constant block size
};

struct Pipeline {
  std::string name;
  VkPipeline handle = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkDescriptorSetLayout set_layout = VK_NULL_HANDLE;
  uint32_t bindings = 0;
  // Per binding, as the shader declares it: a storage buffer, or a uniform texel buffer (a
  // samplerBuffer, read with texelFetch; its argument names the texel format, gpu::in_texels).
  std::vector<VkDescriptorType> binding_types;
  uint32_t push_constant_bytes = 0;
  uint32_t local_size[3] = {1, 1, 1};
  ShaderInterface interface;  // as reflected from the SPIR-V
  std::string key;            // shader, local size and constants: what makes it a pipeline of its own
  double create_seconds = 0;  // wall time of vkCreateComputePipelines (the driver's compile)
};

class PipelineCache {
 public:
  // `persist_path` (gpu/pipeline_cache_file.h): the driver's cache data is read from it here and
  // written back by save() when pipelines were created since; "" keeps the cache in memory.
  PipelineCache(VkDevice device, const DeviceInfo& info, std::string persist_path = "");
  // Saves (see save()); a failure to save is printed as a warning, never thrown.
  ~PipelineCache();
  PipelineCache(const PipelineCache&) = delete;
  PipelineCache& operator=(const PipelineCache&) = delete;

  // Created on first use, then cached by (shader, local size, constants). Throws
  // Error(Unsupported) when the work group or shared memory exceeds the device's limits, and
  // Error(Internal) when the description does not match the shader's interface.
  const Pipeline& get(const PipelineDesc& desc);
  size_t size() const { return cache_.size(); }
  // Every pipeline made so far, in creation order, and the wall seconds their creation took.
  std::vector<const Pipeline*> created() const;
  double creation_seconds() const { return creation_seconds_; }
  // What became of the persistent cache at creation ("loaded N bytes from PATH", "none yet at
  // PATH", "ignored PATH: why"); "" when there is none.
  const std::string& persist_status() const { return persist_status_; }
  // Writes the driver's cache data to the persist path when pipelines were created since it was
  // read or last saved. Error(Io) naming the file.
  void save();

 private:
  void validate(const PipelineDesc& desc, const ShaderInterface& iface) const;
  void check_descriptor_limits(const std::string& name, const ShaderInterface& iface) const;

  VkDevice device_;
  const DeviceInfo& info_;
  VkPipelineCache vk_cache_ = VK_NULL_HANDLE;
  std::map<std::string, std::unique_ptr<Pipeline>> cache_;
  std::vector<const Pipeline*> order_;
  double creation_seconds_ = 0;
  std::string persist_path_, persist_status_;
  size_t created_since_save_ = 0;
};

}  // namespace focustune::gpu
