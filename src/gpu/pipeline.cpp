#include "gpu/pipeline.h"

#include <algorithm>
#include <cstdio>

#include "common/error.h"
#include "common/stopwatch.h"
#include "gpu/device_info.h"
#include "gpu/pipeline_cache_file.h"
#include "gpu/shader_registry.h"
#include "gpu/spirv_reflect.h"
#include "gpu/vk_check.h"

namespace focustune::gpu {

const EmbeddedShader& find_shader(std::string_view name) {
  for (const auto& s : embedded_shaders())
    if (name == s.name) return s;
  fail(ErrorCode::Internal, "no embedded shader variant named '" + std::string(name) + "'");
}

PipelineCache::PipelineCache(VkDevice device, const DeviceInfo& info, std::string persist_path)
    : device_(device), info_(info), persist_path_(std::move(persist_path)) {
  LoadedPipelineCache loaded;
  if (!persist_path_.empty()) {
    loaded = read_pipeline_cache_file(persist_path_, info_);
    persist_status_ = loaded.status;
  }
  VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  ci.initialDataSize = loaded.data.size();
  ci.pInitialData = loaded.data.empty() ? nullptr : loaded.data.data();
  VkResult r = vkCreatePipelineCache(device_, &ci, nullptr, &vk_cache_);
  if (r != VK_SUCCESS && !loaded.data.empty()) {
    // A driver may refuse data its header check passed; start empty rather than fail the job.
    persist_status_ = "ignored " + persist_path_ + ": the driver refused it";
    ci.initialDataSize = 0;
    ci.pInitialData = nullptr;
    r = vkCreatePipelineCache(device_, &ci, nullptr, &vk_cache_);
  }
  FT_VK(r);
}

void PipelineCache::save() {
  if (persist_path_.empty() || created_since_save_ == 0) return;
  size_t bytes = 0;
  FT_VK(vkGetPipelineCacheData(device_, vk_cache_, &bytes, nullptr));
  std::vector<uint8_t> data(bytes);
  FT_VK(vkGetPipelineCacheData(device_, vk_cache_, &bytes, data.data()));
  data.resize(bytes);
  write_pipeline_cache_file(persist_path_, data);
  created_since_save_ = 0;
}

PipelineCache::~PipelineCache() {
  try {
    save();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "focustune: warning: the pipeline cache was not saved: %s\n", e.what());
  }
  for (auto& [key, p] : cache_) {
    vkDestroyPipeline(device_, p->handle, nullptr);
    vkDestroyPipelineLayout(device_, p->layout, nullptr);
    vkDestroyDescriptorSetLayout(device_, p->set_layout, nullptr);
  }
  vkDestroyPipelineCache(device_, vk_cache_, nullptr);
}

static std::string cache_key(const PipelineDesc& d) {
  std::string key = d.shader;
  for (uint32_t v : d.local_size) key += "," + std::to_string(v);
  key += ";";
  for (uint32_t v : d.constants) key += std::to_string(v) + ",";
  return key;
}

// The device's descriptor limits, which the validation layer checks only against the real device,
// never against a profile: a kernel binding more storage buffers than a phone allows must fail
// here, loudly, on any machine.
void PipelineCache::check_descriptor_limits(const std::string& n, const ShaderInterface& iface) const {
  const uint32_t storage = uint32_t(iface.storage_buffer_bindings.size());
  const uint32_t texels = uint32_t(iface.texel_buffer_bindings.size());
  const auto over = [&](uint32_t used, const char* what, const char* limit, uint32_t allowed) {
    if (used > allowed)
      fail(ErrorCode::Unsupported, "kernel '" + n + "' binds " + std::to_string(used) + " " + what + ", more than the " +
                                       limit + " of " + std::to_string(allowed) + " on " + info_.display_name());
  };
  over(storage, "storage buffers", "maxPerStageDescriptorStorageBuffers", info_.max_per_stage_storage_buffers);
  over(storage, "storage buffers", "maxDescriptorSetStorageBuffers", info_.max_descriptor_set_storage_buffers);
  over(texels, "uniform texel buffers", "maxPerStageDescriptorSampledImages", info_.max_per_stage_sampled_images);
  over(texels, "uniform texel buffers", "maxDescriptorSetSampledImages", info_.max_descriptor_set_sampled_images);
  over(storage + texels, "descriptors", "maxPerStageResources", info_.max_per_stage_resources);
}

void PipelineCache::validate(const PipelineDesc& desc, const ShaderInterface& iface) const {
  const std::string& n = desc.shader;
  const uint64_t invocations = uint64_t(desc.local_size[0]) * desc.local_size[1] * desc.local_size[2];
  if (invocations == 0 || invocations > info_.max_workgroup_invocations)
    fail(ErrorCode::Unsupported, "kernel '" + n + "': work group of " + std::to_string(invocations) +
                                     " invocations exceeds the device's maxComputeWorkGroupInvocations (" +
                                     std::to_string(info_.max_workgroup_invocations) + ")");
  for (int i = 0; i < 3; ++i)
    if (desc.local_size[i] > info_.max_workgroup_size[i])
      fail(ErrorCode::Unsupported, "kernel '" + n + "': local size " + std::to_string(desc.local_size[i]) +
                                       " exceeds maxComputeWorkGroupSize[" + std::to_string(i) + "]");
  if (desc.shared_bytes > info_.max_shared_memory)
    fail(ErrorCode::Unsupported, "kernel '" + n + "': " + std::to_string(desc.shared_bytes) +
                                     " bytes of shared memory exceed the device's maxComputeSharedMemorySize (" +
                                     std::to_string(info_.max_shared_memory) + ")");
  if (desc.push_constant_bytes > 128 || desc.push_constant_bytes > info_.max_push_constants_size)
    fail(ErrorCode::Unsupported, "kernel '" + n + "': push constants larger than 128 bytes");

  check_descriptor_limits(n, iface);
  if (iface.uses_shared_memory && desc.shared_bytes == 0)
    fail(ErrorCode::Internal, "kernel '" + n + "' declares shared memory but its pipeline description gives no size, "
                              "so maxComputeSharedMemorySize could not be checked");

  std::vector<uint32_t> expected(desc.bindings), declared = iface.storage_buffer_bindings;
  for (uint32_t i = 0; i < desc.bindings; ++i) expected[i] = i;
  declared.insert(declared.end(), iface.texel_buffer_bindings.begin(), iface.texel_buffer_bindings.end());
  std::sort(declared.begin(), declared.end());
  if (declared != expected || !iface.other_descriptor_sets.empty() || !iface.other_bindings.empty())
    fail(ErrorCode::Internal, "kernel '" + n + "': host expects " + std::to_string(desc.bindings) +
                                  " buffers at bindings 0..n-1 of set 0, the shader declares " +
                                  std::to_string(iface.storage_buffer_bindings.size()) + " storage and " +
                                  std::to_string(iface.texel_buffer_bindings.size()) + " texel buffers" +
                                  (iface.other_bindings.empty() ? "" : " and other descriptors"));
  if (iface.push_constant_bytes != desc.push_constant_bytes)
    fail(ErrorCode::Internal, "kernel '" + n + "': host push constants are " +
                                  std::to_string(desc.push_constant_bytes) + " bytes, the shader's block is " +
                                  std::to_string(iface.push_constant_bytes));
  if (!iface.push_constants_are_32bit_scalars)
    fail(ErrorCode::Internal, "kernel '" + n + "': push constants must be 32-bit scalars only");
  const uint32_t spec_count = 3 + static_cast<uint32_t>(desc.constants.size());
  for (uint32_t id : iface.spec_ids)
    if (id >= spec_count)
      fail(ErrorCode::Internal, "kernel '" + n + "' declares specialization constant " + std::to_string(id) +
                                    " but the host passes only ids 0.." + std::to_string(spec_count - 1));
}

const Pipeline& PipelineCache::get(const PipelineDesc& desc) {
  const std::string key = cache_key(desc);
  if (auto it = cache_.find(key); it != cache_.end()) {
    const Pipeline& cached = *it->second;
    // The key holds only what specialises the code; the rest of the description must still agree.
    if (desc.bindings != cached.bindings || desc.push_constant_bytes != cached.push_constant_bytes ||
        desc.shared_bytes > info_.max_shared_memory)
      validate(desc, cached.interface);
    return cached;
  }

  const std::string& n = desc.shader;
  const EmbeddedShader& shader = find_shader(n);
  const ShaderInterface iface = reflect_spirv(shader.code, shader.words, n);
  validate(desc, iface);

  auto p = std::make_unique<Pipeline>();
  p->name = n;
  p->interface = iface;
  p->bindings = desc.bindings;
  p->push_constant_bytes = desc.push_constant_bytes;
  std::copy(desc.local_size, desc.local_size + 3, p->local_size);

  std::vector<VkDescriptorSetLayoutBinding> bindings(desc.bindings);
  p->binding_types.assign(desc.bindings, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER);
  for (uint32_t i : iface.texel_buffer_bindings) p->binding_types[i] = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
  for (uint32_t i = 0; i < desc.bindings; ++i)
    bindings[i] = {i, p->binding_types[i], 1, VK_SHADER_STAGE_COMPUTE_BIT, nullptr};
  VkDescriptorSetLayoutCreateInfo dl{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dl.bindingCount = desc.bindings;
  dl.pBindings = bindings.data();
  FT_VK(vkCreateDescriptorSetLayout(device_, &dl, nullptr, &p->set_layout));

  VkPushConstantRange pc{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc.push_constant_bytes};
  VkPipelineLayoutCreateInfo pl{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  pl.setLayoutCount = 1;
  pl.pSetLayouts = &p->set_layout;
  pl.pushConstantRangeCount = desc.push_constant_bytes ? 1 : 0;
  pl.pPushConstantRanges = &pc;
  VkResult r = vkCreatePipelineLayout(device_, &pl, nullptr, &p->layout);
  if (r != VK_SUCCESS) {
    vkDestroyDescriptorSetLayout(device_, p->set_layout, nullptr);
    FT_VK(r);
  }

  VkShaderModuleCreateInfo sm{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  sm.codeSize = shader.words * sizeof(uint32_t);
  sm.pCode = shader.code;
  VkShaderModule module = VK_NULL_HANDLE;
  r = vkCreateShaderModule(device_, &sm, nullptr, &module);

  std::vector<uint32_t> values(desc.local_size, desc.local_size + 3);
  values.insert(values.end(), desc.constants.begin(), desc.constants.end());
  std::vector<VkSpecializationMapEntry> entries;
  for (uint32_t id : iface.spec_ids)
    entries.push_back({id, id * uint32_t(sizeof(uint32_t)), sizeof(uint32_t)});
  VkSpecializationInfo spec{static_cast<uint32_t>(entries.size()), entries.data(), values.size() * sizeof(uint32_t),
                            values.data()};

  if (r == VK_SUCCESS) {
    VkComputePipelineCreateInfo ci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
    ci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
    ci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    ci.stage.module = module;
    ci.stage.pName = "main";
    ci.stage.pSpecializationInfo = &spec;
    ci.layout = p->layout;
    const auto t0 = SteadyClock::now();
    r = vkCreateComputePipelines(device_, vk_cache_, 1, &ci, nullptr, &p->handle);
    p->create_seconds = seconds_since(t0);
    vkDestroyShaderModule(device_, module, nullptr);
  }
  if (r != VK_SUCCESS) {
    vkDestroyPipelineLayout(device_, p->layout, nullptr);
    vkDestroyDescriptorSetLayout(device_, p->set_layout, nullptr);
    throw_vk_error(r, ("creating the pipeline for kernel '" + n + "'").c_str(), __FILE__, __LINE__);
  }
  p->key = key;
  creation_seconds_ += p->create_seconds;
  ++created_since_save_;
  const Pipeline& ref = *p;
  order_.push_back(p.get());
  cache_[key] = std::move(p);
  return ref;
}

std::vector<const Pipeline*> PipelineCache::created() const { return order_; }

}  // namespace focustune::gpu
