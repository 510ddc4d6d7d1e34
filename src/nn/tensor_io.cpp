#include "nn/tensor_io.h"

#include "common/half.h"

namespace focustune::nn {

gpu::Buffer upload_floats(gpu::Context& ctx, const std::vector<float>& data, DType dtype, const std::string& name) {
  gpu::Buffer b = ctx.create_buffer(data.size() * dtype_bytes(dtype), name);
  if (dtype == DType::F32) {
    ctx.upload(b, data.data(), data.size() * sizeof(float));
  } else {
    std::vector<uint16_t> h(data.size());
    for (size_t i = 0; i < data.size(); ++i) h[i] = float_to_half(data[i]);
    ctx.upload(b, h.data(), h.size() * sizeof(uint16_t));
  }
  return b;
}

std::vector<float> download_floats(gpu::Context& ctx, const gpu::Buffer& buffer, size_t n, DType dtype) {
  std::vector<float> out(n);
  if (dtype == DType::F32) {
    ctx.download(buffer, out.data(), n * sizeof(float));
  } else {
    std::vector<uint16_t> h(n);
    ctx.download(buffer, h.data(), n * sizeof(uint16_t));
    for (size_t i = 0; i < n; ++i) out[i] = half_to_float(h[i]);
  }
  return out;
}

}  // namespace focustune::nn
