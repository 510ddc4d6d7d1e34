#include "common/numeric.h"
#include "nn/ops/elementwise.h"
#include "nn/reference/elementwise.h"
#include "nn/selfcheck/checks.h"
#include "nn/tensor_io.h"

namespace focustune::nn::selfcheck {

void check_elementwise(gpu::Context& ctx, Results& out) {
  const uint32_t n = 1237;
  for (DType t : {DType::F32, DType::F16}) {
    if (t == DType::F16 && !ctx.info().storage_16bit) continue;
    const auto a = round_to_half(random_vector(n, 11)), b = round_to_half(random_vector(n, 12));
    gpu::Buffer ga = upload_floats(ctx, a, t, "a"), gb = upload_floats(ctx, b, t, "b");
    gpu::Buffer gc = ctx.create_buffer(n * dtype_bytes(t), "c");
    gpu::Stream s(ctx);
    add(s, {&ga}, {&gb}, {&gc}, n, t, true);
    s.submit();
    auto want = ref::add(a, b, true);
    if (t == DType::F16) want = round_to_half(want);
    CheckResult r{std::string("add_") + dtype_suffix(t), "n=" + std::to_string(n), 0, 0, false, {}};
    r.error = max_abs_error(download_floats(ctx, gc, n, t), want);
    r.passed = r.error <= r.tolerance;
    out.push_back(r);
  }
}

}  // namespace focustune::nn::selfcheck
