#include "common/numeric.h"
#include "nn/ops/pool.h"
#include "nn/ops/resize.h"
#include "cpu_reference/pool_resize.h"
#include "selfcheck/checks.h"
#include "nn/tensor_io.h"

namespace focustune::selfcheck {

namespace {
// Tolerances as in tests/test_pool.cpp and tests/test_resize.cpp: relative, absolute below 1.
double tolerance(nn::DType t) { return t == nn::DType::F16 ? 1e-3 : 1e-6; }

void check_pool(gpu::Context& ctx, nn::DType t, Results& out) {
  const uint32_t planes = 3, h = 37, w = 45, k = 4, stride = 4;
  const uint32_t oh = nn::pool_output_size(h, k, stride), ow = nn::pool_output_size(w, k, stride);
  const auto x = round_to_half(random_vector(size_t(planes) * h * w, 61, -2.0f, 3.0f));
  gpu::Buffer gx = nn::upload_floats(ctx, x, t, "pool in");
  gpu::Buffer gy = ctx.create_buffer(size_t(planes) * oh * ow * nn::dtype_bytes(t), "pool out");
  gpu::Stream s(ctx);
  nn::avg_pool2d(s, {&gx}, {&gy}, 1, planes, h, w, k, stride, t, t);
  s.submit();
  CheckResult r{std::string("avgpool_") + nn::dtype_suffix(t), "3x37x45 k4 s4", 0, tolerance(t), false, {}};
  r.error = max_relative_error(nn::download_floats(ctx, gy, size_t(planes) * oh * ow, t),
                               cpu_reference::avg_pool2d(x, planes, h, w, k, stride));
  r.passed = r.error <= r.tolerance;
  out.push_back(r);
}

void check_resize(gpu::Context& ctx, nn::DType t, uint32_t h, uint32_t w, uint32_t oh, uint32_t ow, Results& out) {
  const uint32_t planes = 2;
  const auto x = round_to_half(random_vector(size_t(planes) * h * w, 62, -2.0f, 3.0f));
  gpu::Buffer gx = nn::upload_floats(ctx, x, t, "resize in");
  gpu::Buffer gy = ctx.create_buffer(size_t(planes) * oh * ow * nn::dtype_bytes(t), "resize out");
  gpu::Stream s(ctx);
  nn::resize_bilinear(s, {&gx}, {&gy}, 1, planes, h, w, oh, ow, t, t);
  s.submit();
  const std::string shape =
      "2x" + std::to_string(h) + "x" + std::to_string(w) + " -> " + std::to_string(oh) + "x" + std::to_string(ow);
  // fp32: 1e-5, not the pooling's 1e-6: SPIR-V lets a driver fuse the weights' multiply-adds
  // (measured 1.9e-6 on aarch64 lavapipe; a misplaced sample is off by 0.1 or more).
  CheckResult r{std::string("resize_bilinear_") + nn::dtype_suffix(t), shape, 0, t == nn::DType::F16 ? 1e-3 : 1e-5,
                false, {}};
  r.error = max_relative_error(nn::download_floats(ctx, gy, size_t(planes) * oh * ow, t),
                               cpu_reference::resize_bilinear(x, planes, h, w, oh, ow));
  r.passed = r.error <= r.tolerance;
  out.push_back(r);
}
}  // namespace

void check_pool_resize(gpu::Context& ctx, Results& out) {
  for (nn::DType t : {nn::DType::F32, nn::DType::F16}) {
    if (t == nn::DType::F16 && !ctx.info().storage_16bit) continue;
    check_pool(ctx, t, out);
    check_resize(ctx, t, 13, 17, 53, 67, out);  // up, uneven ratios
    check_resize(ctx, t, 61, 83, 29, 31, out);  // down
  }
}

}  // namespace focustune::selfcheck
