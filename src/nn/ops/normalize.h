#pragma once
// Instance normalisation without affine parameters: XFeat's per-image standardisation of the
// grayscale input (torch.nn.InstanceNorm2d defaults).
//
// The per-plane mean and variance are reduced in passes with bounded work per work group
// (Welford within an invocation, Chan merges across invocations and passes), robust in fp32 for
// large planes (480 x 640 and beyond). The partial moments live in a scratch range the caller
// provides, as for reduce_sum (nn/ops/reduce.h): size it with instance_norm_scratch_bytes(),
// keep it alive until the stream is submitted, reuse it freely; its offset must be a multiple of
// minStorageBufferOffsetAlignment; the input and output ranges may start at any multiple of their
// element size.
#include <cstdint>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::nn {

// Scratch bytes instance_norm needs for `planes` (batch x channels) planes of `plane_size`
// (height x width) values on this device; never 0.
VkDeviceSize instance_norm_scratch_bytes(const gpu::Context& ctx, uint32_t planes, uint32_t plane_size);

// out = (in - mean) / sqrt(var + eps) per (n, c) plane of an NCHW tensor, var the biased variance
// over height x width; fp32 arithmetic, storage `in_type` / `out_type`. `out` may be the same
// range as `in` when in_type == out_type (in place); other overlaps are rejected. Throws
// Error(InvalidArgument) for an empty plane, a negative or non-finite eps, or a range too small
// for the shape.
void instance_norm(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, gpu::BufferRange scratch, uint32_t batch,
                   uint32_t channels, uint32_t height, uint32_t width, DType in_type, DType out_type,
                   float eps = 1e-5f);

}  // namespace focustune::nn
