#pragma once
// Average pooling (XFeat's skip path: 4x4 stride 4 on the standardised grayscale image).
#include <cstdint>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::nn {

// Output side of a k-window, stride-s pool without padding: floor((in - k) / s) + 1, as
// torch.nn.AvgPool2d. Throws Error(InvalidArgument) when k or s is 0 or k > in.
uint32_t pool_output_size(uint32_t in, uint32_t kernel, uint32_t stride);

// out[n, c] = k x k averages of in[n, c] (NCHW, batch x channels planes of height x width),
// at stride `stride`, no padding; fp32 arithmetic, in and out stored as `in_type` / `out_type`.
// `out` holds batch x channels x pool_output_size(height) x pool_output_size(width) values.
// Throws Error(InvalidArgument) for an impossible shape or a range too small for it.
// Tensor ranges may start at any offset that is a multiple of their element size.
void avg_pool2d(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, uint32_t batch, uint32_t channels,
                uint32_t height, uint32_t width, uint32_t kernel, uint32_t stride, DType in_type, DType out_type);

}  // namespace focustune::nn
