#pragma once
// Helpers every op uses to size its launch from the device limits (docs/portability.md:
// at most 128 invocations and 16 KiB of shared memory unless the device says more).
#include <algorithm>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "gpu/context.h"
#include "nn/dtype.h"

namespace focustune::nn {

// Work-group width for simple 1D element-wise kernels.
inline uint32_t local_size_1d(const gpu::Context& ctx) {
  return std::min<uint32_t>(128, std::min(ctx.info().max_workgroup_invocations, ctx.info().max_workgroup_size[0]));
}

// fp16 storage needs storageBuffer16BitAccess; callers pick F32 on devices without it.
inline void require_dtype(const gpu::Context& ctx, DType dtype, const char* op) {
  if (dtype == DType::F16 && !ctx.info().storage_16bit)
    fail(ErrorCode::Unsupported, std::string(op) + ": fp16 storage is not supported by " + ctx.info().name);
}

inline uint64_t ceil_div(uint64_t a, uint64_t b) { return (a + b - 1) / b; }

// The texel format a kernel reads `dtype` values through (gpu::in_texels): one value or a quad
// per texel.
inline VkFormat texel_format(DType dtype, bool quads) {
  if (dtype == DType::F16) return quads ? VK_FORMAT_R16G16B16A16_SFLOAT : VK_FORMAT_R16_SFLOAT;
  return quads ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
}

// Element-wise kernels with a quad variant (shaders/include/quads.glsl) take a vec4 per
// invocation where the element count and every view's first element are multiples of 4: on
// lavapipe each storage access costs a loop over the lanes whatever its width, so the variant
// runs 1.7-2x faster. Returns the elements per invocation, 4 or 1.
inline uint32_t quad_width(uint64_t count, uint64_t first = 0) { return count % 4 == 0 && first % 4 == 0 ? 4 : 1; }

// The pipeline name of `kernel` at that width, e.g. "add_q4_f32" or "add_f32" (suffix "f32"),
// "adamw_q4" or "adamw" (no suffix).
inline std::string quad_variant(const std::string& kernel, uint32_t width, const std::string& suffix = "") {
  return kernel + (width == 4 ? "_q4" : "") + (suffix.empty() ? "" : "_" + suffix);
}

}  // namespace focustune::nn
