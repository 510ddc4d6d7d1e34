#include <cmath>
#include <string>

#include "common/numeric.h"
#include "nn/ops/conv2d.h"
#include "cpu_reference/conv2d.h"
#include "selfcheck/checks.h"
#include "nn/tensor_io.h"

namespace focustune::selfcheck {

namespace {
// As in tests/test_conv2d.cpp: max |got - want| / max(|want|, 1). fp32 accumulation over K <= 600
// terms of O(1) outputs; fp16 adds the final rounding of the output (2^-11 relative).
double tolerance(nn::DType t) { return t == nn::DType::F16 ? 2e-3 : 1e-5; }

struct Shape {
  uint32_t cin, h, w, cout, k, stride, pad;
  bool bias, relu;
};

void check_one(gpu::Context& ctx, nn::DType t, const Shape& c, uint32_t seed, Results& out) {
  cpu_reference::Conv2dShape rs{1, c.cin, c.h, c.w, c.cout, c.k, c.k, c.stride, c.stride, c.pad, c.pad};
  nn::Conv2dArgs a;
  a.in_channels = c.cin;
  a.height = c.h;
  a.width = c.w;
  a.out_channels = c.cout;
  a.kernel_h = a.kernel_w = c.k;
  a.stride_h = a.stride_w = c.stride;
  a.pad_h = a.pad_w = c.pad;
  a.relu = c.relu;
  a.dtype = t;
  // PyTorch's init U(+-1/sqrt(fan_in)) keeps the outputs O(1), so the tolerance means the same
  // for every shape.
  const float bound = 1.0f / std::sqrt(float(c.cin * c.k * c.k));
  auto x = random_vector(size_t(c.cin) * c.h * c.w, seed);
  if (t == nn::DType::F16) x = round_to_half(x);
  const auto w = random_vector(size_t(c.cout) * c.cin * c.k * c.k, seed + 1, -bound, bound);
  const auto b = c.bias ? random_vector(c.cout, seed + 2, -bound, bound) : std::vector<float>{};
  auto want = cpu_reference::conv2d(rs, x, w, b, c.relu);
  if (t == nn::DType::F16) want = round_to_half(want);

  gpu::Buffer gx = nn::upload_floats(ctx, x, t, "conv x");
  gpu::Buffer gw = nn::upload_floats(ctx, w, nn::DType::F32, "conv w");
  gpu::Buffer gb = c.bias ? nn::upload_floats(ctx, b, nn::DType::F32, "conv b") : gpu::Buffer{};
  gpu::Buffer gy = ctx.create_buffer(want.size() * nn::dtype_bytes(t), "conv y");
  a.input = {&gx};
  a.weights = {&gw};
  if (c.bias) a.bias = {&gb};
  a.output = {&gy};
  gpu::Stream s(ctx);
  nn::conv2d(s, a);
  s.submit();

  const std::string shape = std::to_string(c.cin) + "x" + std::to_string(c.h) + "x" + std::to_string(c.w) + " -> " +
                            std::to_string(c.cout) + " k" + std::to_string(c.k) + " s" + std::to_string(c.stride) +
                            " p" + std::to_string(c.pad) + (c.bias ? " bias" : "") + (c.relu ? " relu" : "");
  CheckResult r{nn::conv2d_kernel_name(ctx, a), shape, 0, tolerance(t), false, {}};
  r.error = max_relative_error(nn::download_floats(ctx, gy, want.size(), t), want, 1.0);
  r.passed = r.error <= r.tolerance;
  if (!r.passed) r.detail = "max relative error above tolerance";
  out.push_back(r);
}
}  // namespace

void check_conv2d(gpu::Context& ctx, Results& out) {
  // Odd channel counts and sizes, so every tile has tails; few-channel shapes like the XFeat stem
  // and wider ones like its later blocks, to reach each kernel nn::conv2d() picks by shape.
  const Shape shapes[] = {
      {13, 31, 33, 65, 3, 1, 1, true, true},   // 3x3 s1, general tiles
      {13, 17, 23, 24, 3, 2, 1, true, false},  // 3x3 s2
      {64, 13, 17, 65, 1, 1, 0, true, true},   // 1x1 s1
      {13, 31, 33, 24, 1, 2, 0, false, false}, // 1x1 s2, no bias
      {1, 37, 45, 4, 3, 1, 1, true, true},     // few channels: 1 -> 4
      {4, 37, 45, 8, 3, 2, 1, true, true},     // 4 -> 8 s2
      {5, 19, 21, 7, 3, 1, 0, false, true},    // no padding, no bias
  };
  uint32_t seed = 71;
  for (nn::DType t : {nn::DType::F32, nn::DType::F16}) {
    if (t == nn::DType::F16 && !ctx.info().storage_16bit) continue;
    for (const Shape& c : shapes) check_one(ctx, t, c, seed += 3, out);
  }
}

}  // namespace focustune::selfcheck
