#pragma once
// Bilinear resizing (XFeat's fusion upsampling of the 1/16 and 1/32 maps to 1/8, and image
// resizing to height 480).
#include <cstdint>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::nn {

// out[n, c] (out_height x out_width) = in[n, c] (height x width) resampled bilinearly with
// PyTorch's F.interpolate(mode='bilinear', align_corners=False) convention, up or down, without
// antialiasing; fp32 arithmetic, storage `in_type` / `out_type`. Throws Error(InvalidArgument)
// for a zero size or a range too small for its shape.
// Tensor ranges may start at any offset that is a multiple of their element size.
void resize_bilinear(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, uint32_t batch, uint32_t channels,
                     uint32_t height, uint32_t width, uint32_t out_height, uint32_t out_width, DType in_type,
                     DType out_type);

}  // namespace focustune::nn
