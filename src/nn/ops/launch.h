#pragma once
// Helpers every op uses to size its launch from the device limits (DESIGN.md section 5:
// at most 128 invocations and 16 KiB of shared memory unless the device says more).
#include <algorithm>
#include <cstdint>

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

}  // namespace focustune::nn
