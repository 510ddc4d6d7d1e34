#pragma once
// Element-wise kernels.
#include <cstdint>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::nn {

// c = a + b over n elements (optionally ReLU(a + b)); all three of type `dtype`.
void add(gpu::Stream& s, gpu::BufferRange a, gpu::BufferRange b, gpu::BufferRange c, uint32_t n, DType dtype,
         bool relu = false);

}  // namespace focustune::nn
