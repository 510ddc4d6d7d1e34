#pragma once
// A window of every NCHW plane, replicating edge values outside the input: replicate padding
// (XFeat pads to multiples of 32) and cropping (back to ceil(H/8) x ceil(W/8)) in one op.
#include <cstdint>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::nn {

struct WindowArgs {
  uint32_t planes = 1;  // batch * channels
  uint32_t in_h = 0, in_w = 0;
  uint32_t out_h = 0, out_w = 0;
  int32_t origin_y = 0, origin_x = 0;  // where the window's top-left sits in the input
  DType in_type = DType::F32, out_type = DType::F32;
  gpu::BufferRange input, output;
};

void copy_window(gpu::Stream& s, const WindowArgs& args);

}  // namespace focustune::nn
