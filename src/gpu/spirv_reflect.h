#pragma once
// Just enough SPIR-V reflection to check host code against the shader it drives
// (docs/portability.md#push-constants): which descriptor bindings exist, how big the push-constant
// block is, which specialization constants it declares, and whether the block holds only 32-bit
// scalars.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace focustune::gpu {

struct ShaderInterface {
  std::vector<uint32_t> storage_buffer_bindings;  // set 0, sorted
  std::vector<uint32_t> texel_buffer_bindings;    // uniform samplerBuffer at set 0, sorted
  std::vector<uint32_t> other_bindings;           // images, samplers, storage texel buffers (unsupported)
  std::vector<uint32_t> other_descriptor_sets;    // bindings in sets other than 0 (unsupported)
  uint32_t push_constant_bytes = 0;
  bool push_constants_are_32bit_scalars = true;
  std::vector<uint32_t> spec_ids;  // sorted
  // Declares workgroup (shared) memory. Its size often depends on specialization constants, so
  // the host states it (PipelineDesc::shared_bytes); this says that it must.
  bool uses_shared_memory = false;
};

ShaderInterface reflect_spirv(const uint32_t* code, size_t words, const std::string& name);

}  // namespace focustune::gpu
