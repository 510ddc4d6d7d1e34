#pragma once
// Sum reductions: loss totals (one sum over a batch) and per-row sums (bias gradients of
// channel-major gradients).
//
// Long sums run in several passes with bounded work per work group, and the partial results of
// the passes live in a scratch range the caller provides: ask reduce_sum_scratch_bytes() for its
// size, allocate it once (ctx.create_buffer) and reuse it across calls. It must stay alive until
// the stream is submitted; reusing it for several reductions on one stream is safe (the stream
// orders the accesses). Its offset must be a multiple of minStorageBufferOffsetAlignment; the
// input and output ranges may start at any multiple of their element size.
#include <cstdint>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::nn {

// Scratch bytes reduce_sum_rows(rows, cols) needs on this device; never 0.
VkDeviceSize reduce_sum_scratch_bytes(const gpu::Context& ctx, uint32_t rows, uint32_t cols);

// out[r] = scale * sum over c of in[r * cols + c], for r < rows; `in` stored as `in_type`, `out`
// always fp32 (rows floats), fp32 accumulation in a tree (error O(log cols) ulps of the sum of
// |in|). cols = 0 gives zeros. Throws Error(InvalidArgument) when a range is too small for the
// shape or the input exceeds 32-bit indexing.
void reduce_sum_rows(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, gpu::BufferRange scratch, uint32_t rows,
                     uint32_t cols, DType in_type, float scale = 1.0f);

// out[0] = scale * the sum of the n values of `in` (reduce_sum_rows with one row); scratch sized
// by reduce_sum_scratch_bytes(ctx, 1, n).
void reduce_sum(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, gpu::BufferRange scratch, uint32_t n,
                DType in_type, float scale = 1.0f);

}  // namespace focustune::nn
