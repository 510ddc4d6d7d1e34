#pragma once
// Moving float data between the host and GPU buffers of either storage type.
#include <string>
#include <vector>

#include "gpu/context.h"
#include "nn/dtype.h"

namespace focustune::nn {

// A new device buffer holding `data` stored as `dtype` (fp16 rounds to nearest even).
gpu::Buffer upload_floats(gpu::Context& ctx, const std::vector<float>& data, DType dtype, const std::string& name);
// The first n values of `buffer`, widened to float.
std::vector<float> download_floats(gpu::Context& ctx, const gpu::Buffer& buffer, size_t n, DType dtype);

}  // namespace focustune::nn
