#include "common/numeric.h"
#include "nn/ops/elementwise.h"
#include "cpu_reference/elementwise.h"
#include "selfcheck/checks.h"
#include "nn/tensor_io.h"

namespace focustune::selfcheck {

void check_elementwise(gpu::Context& ctx, Results& out) {
  const uint32_t n = 1237;
  for (nn::DType t : {nn::DType::F32, nn::DType::F16}) {
    if (t == nn::DType::F16 && !ctx.info().storage_16bit) continue;
    const auto a = round_to_half(random_vector(n, 11)), b = round_to_half(random_vector(n, 12));
    gpu::Buffer ga = nn::upload_floats(ctx, a, t, "a"), gb = nn::upload_floats(ctx, b, t, "b");
    gpu::Buffer gc = ctx.create_buffer(n * nn::dtype_bytes(t), "c");
    gpu::Stream s(ctx);
    nn::add(s, {&ga}, {&gb}, {&gc}, n, t, true);
    s.submit();
    auto want = cpu_reference::add(a, b, true);
    if (t == nn::DType::F16) want = round_to_half(want);
    CheckResult r{std::string("add_") + nn::dtype_suffix(t), "n=" + std::to_string(n), 0, 0, false, {}};
    r.error = max_abs_error(nn::download_floats(ctx, gc, n, t), want);
    r.passed = r.error <= r.tolerance;
    out.push_back(r);
  }
}

}  // namespace focustune::selfcheck
