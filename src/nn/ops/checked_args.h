#pragma once
// Argument checks shared by the pooling, resize, normalisation and reduction ops. A kernel trusts
// its shape, so every buffer range is checked against the bytes the shape implies before anything
// is recorded, and then trimmed to exactly those bytes: the descriptor and the hazard tracker then
// cover what the kernel touches, not the rest of a larger buffer.
#include <algorithm>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "gpu/context.h"
#include "gpu/stream.h"
#include "nn/dtype.h"
#include "nn/ops/launch.h"

namespace focustune::nn {

inline gpu::BufferRange checked_range(gpu::BufferRange r, uint64_t bytes, const std::string& op, const char* what) {
  if (!r.buffer || !r.buffer->valid()) fail(ErrorCode::InvalidArgument, op + ": " + what + " is an empty buffer");
  const uint64_t total = r.buffer->size();
  if (r.offset >= total)
    fail(ErrorCode::InvalidArgument, op + ": " + what + " offset " + std::to_string(r.offset) +
                                         " is past the end of '" + r.buffer->name() + "' (" + std::to_string(total) +
                                         " bytes)");
  if (r.size != VK_WHOLE_SIZE && r.size > total - r.offset)
    fail(ErrorCode::InvalidArgument,
         op + ": " + what + " range of " + std::to_string(r.size) + " bytes overruns '" + r.buffer->name() + "'");
  const uint64_t available = r.size == VK_WHOLE_SIZE ? total - r.offset : r.size;
  if (available < bytes)
    fail(ErrorCode::InvalidArgument, op + ": " + what + " holds " + std::to_string(available) +
                                         " bytes but the shape needs " + std::to_string(bytes));
  r.size = bytes;
  return r;
}

// A range bound from the nearest offset below it that the device accepts for a descriptor
// (minStorageBufferOffsetAlignment, up to 256 bytes), so tensors may start at any element of a
// buffer; the kernel adds `first` to its indices. Takes a range checked_range() returned.
struct ElementBinding {
  gpu::BufferRange range;
  uint32_t first = 0;
};
// `alignment` 0 means minStorageBufferOffsetAlignment; a texel view passes its own.
inline ElementBinding element_binding(const gpu::Context& ctx, gpu::BufferRange r, size_t element_bytes,
                                      const std::string& op, const char* what, VkDeviceSize alignment = 0) {
  if (r.offset % element_bytes != 0)
    fail(ErrorCode::InvalidArgument,
         op + ": " + what + " offset " + std::to_string(r.offset) + " is not a multiple of the element size");
  const VkDeviceSize align =
      std::max<VkDeviceSize>(alignment ? alignment : ctx.info().min_storage_buffer_offset_alignment, 1);
  const VkDeviceSize base = r.offset / align * align;
  return {{r.buffer, base, r.size + (r.offset - base)}, static_cast<uint32_t>((r.offset - base) / element_bytes)};
}

// Kernels index elements with 32-bit unsigned integers (no 64-bit integer feature needed).
inline uint32_t checked_count(uint64_t n, const std::string& op, const char* what) {
  if (n > 0xffffffffull)
    fail(ErrorCode::InvalidArgument,
         op + ": " + what + " of " + std::to_string(n) + " elements exceeds 32-bit indexing; split the tensor");
  return static_cast<uint32_t>(n);
}

// Everything above for one tensor argument of `count` elements stored as `dtype`: 32-bit
// indexable, supported by the device, held by the range; returns its binding.
inline ElementBinding checked_tensor(const gpu::Context& ctx, gpu::BufferRange r, uint64_t count, DType dtype,
                                     const std::string& op, const char* what) {
  checked_count(count, op, what);
  require_dtype(ctx, dtype, op.c_str());
  return element_binding(ctx, checked_range(r, count * dtype_bytes(dtype), op, what), dtype_bytes(dtype), op, what);
}

// Variant names of kernels built for every (input, output) storage pair: "op_f32", "op_f16",
// "op_f32_f16" (fp32 in, fp16 out), "op_f16_f32".
inline std::string io_variant(const char* op, DType in, DType out) {
  std::string name = std::string(op) + "_" + dtype_suffix(in);
  if (in != out) name += std::string("_") + dtype_suffix(out);
  return name;
}

}  // namespace focustune::nn
