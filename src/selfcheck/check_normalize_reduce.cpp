#include <algorithm>
#include <cmath>

#include "common/numeric.h"
#include "nn/ops/normalize.h"
#include "nn/ops/reduce.h"
#include "cpu_reference/normalize_reduce.h"
#include "selfcheck/checks.h"
#include "nn/tensor_io.h"

namespace focustune::selfcheck {

namespace {
// Tolerances as in tests/test_normalize.cpp and tests/test_reduce.cpp.
void check_instance_norm(gpu::Context& ctx, nn::DType t, Results& out) {
  const uint32_t planes = 2, h = 97, w = 131;  // 12707 values: a merge pass per plane
  const size_t n = size_t(planes) * h * w;
  const auto x = round_to_half(random_vector(n, 71, 0.0f, 1.0f));
  gpu::Buffer gx = nn::upload_floats(ctx, x, t, "norm in"), gy = ctx.create_buffer(n * nn::dtype_bytes(t), "norm out");
  gpu::Buffer scratch = ctx.create_buffer(nn::instance_norm_scratch_bytes(ctx, planes, h * w), "norm scratch");
  gpu::Stream s(ctx);
  nn::instance_norm(s, {&gx}, {&gy}, {&scratch}, 1, planes, h, w, t, t);
  s.submit();
  CheckResult r{
      std::string("instance_norm_") + nn::dtype_suffix(t), "2x97x131", 0, t == nn::DType::F16 ? 1e-3 : 1e-5, false, {}};
  r.error = max_relative_error(nn::download_floats(ctx, gy, n, t), cpu_reference::instance_norm(x, planes, h * w, 1e-5));
  r.passed = r.error <= r.tolerance;
  out.push_back(r);
}

void check_sum(gpu::Context& ctx, nn::DType t, Results& out) {
  const uint32_t n = 1000003;  // three passes on 128-wide groups
  const auto x = round_to_half(random_vector(n, 72, -1.0f, 3.0f));
  gpu::Buffer gx = nn::upload_floats(ctx, x, t, "sum in"), gy = ctx.create_buffer(4, "sum out");
  gpu::Buffer scratch = ctx.create_buffer(nn::reduce_sum_scratch_bytes(ctx, 1, n), "sum scratch");
  gpu::Stream s(ctx);
  nn::reduce_sum(s, {&gx}, {&gy}, {&scratch}, n, t);
  s.submit();
  const double want = cpu_reference::row_sums(x, 1, n)[0], scale = cpu_reference::row_abs_sums(x, 1, n)[0];
  // The error is relative to the sum of |x|, the scale fp32 rounding grows with.
  CheckResult r{std::string("reduce_sum_") + nn::dtype_suffix(t), "n=1000003", 0, 1e-6, false, {}};
  const double e = std::fabs(nn::download_floats(ctx, gy, 1, nn::DType::F32)[0] - want) / scale;
  r.error = std::isnan(e) ? INFINITY : e;
  r.passed = r.error <= r.tolerance;
  out.push_back(r);
}
}  // namespace

void check_normalize_reduce(gpu::Context& ctx, Results& out) {
  for (nn::DType t : {nn::DType::F32, nn::DType::F16}) {
    if (t == nn::DType::F16 && !ctx.info().storage_16bit) continue;
    check_instance_norm(ctx, t, out);
    check_sum(ctx, t, out);
  }
}

}  // namespace focustune::selfcheck
