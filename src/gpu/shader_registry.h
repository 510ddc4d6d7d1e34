#pragma once
// The SPIR-V of every shader variant, embedded at build time (cmake/Shaders.cmake).
#include <cstddef>
#include <cstdint>
#include <string_view>
#include <vector>

namespace focustune::gpu {

struct EmbeddedShader {
  const char* name;  // variant name, e.g. "gemm_nt_f32"
  const uint32_t* code;
  size_t words;
};

const std::vector<EmbeddedShader>& embedded_shaders();  // generated
// Throws Error(Internal) when no variant has that name.
const EmbeddedShader& find_shader(std::string_view name);

}  // namespace focustune::gpu
