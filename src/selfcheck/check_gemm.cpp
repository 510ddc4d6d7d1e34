#include <algorithm>
#include <cmath>
#include <string>

#include "common/numeric.h"
#include "nn/ops/gemm.h"
#include "cpu_reference/gemm.h"
#include "selfcheck/checks.h"
#include "nn/tensor_io.h"

namespace focustune::selfcheck {

namespace {
// As in tests/test_gemm.cpp: max |got - want| / max |want|; fp16 inputs are rounded on the host
// first and C is fp32, so fp16 storage shares the fp32 tolerance.
constexpr double kTol = 1e-5;

void check_one(gpu::Context& ctx, nn::GemmForm form, nn::DType ad, nn::DType bd, Results& out) {
  const uint32_t m = 127, n = 65, k = 33;
  // Packed views hold m * k and k * n values in every form; only their meaning changes.
  const auto a = round_to_half(random_vector(size_t(m) * k, 71));
  const auto b = round_to_half(random_vector(size_t(k) * n, 72));
  const auto bias = random_vector(n, 73);
  const auto c0 = random_vector(size_t(m) * n, 74);
  std::vector<float> want = c0;
  const bool relu = form != nn::GemmForm::TN, accumulate = form == nn::GemmForm::TN;
  cpu_reference::gemm(form, m, n, k, a, 0, b, 0, want, 0, bias, relu, accumulate);

  gpu::Buffer ga = nn::upload_floats(ctx, a, ad, "gemm a"), gb = nn::upload_floats(ctx, b, bd, "gemm b");
  gpu::Buffer gbias = nn::upload_floats(ctx, bias, nn::DType::F32, "gemm bias");
  gpu::Buffer gc = nn::upload_floats(ctx, c0, nn::DType::F32, "gemm c");
  nn::GemmArgs g;
  g.form = form;
  g.m = m;
  g.n = n;
  g.k = k;
  g.a_dtype = ad;
  g.b_dtype = bd;
  g.a = {&ga};
  g.b = {&gb};
  g.c = {&gc};
  g.bias = {&gbias};
  g.relu = relu;
  g.accumulate = accumulate;
  gpu::Stream s(ctx);
  nn::gemm(s, g);
  s.submit();

  const char* f = form == nn::GemmForm::NN ? "nn" : form == nn::GemmForm::NT ? "nt" : "tn";
  std::string kernel = std::string("gemm_") + f;
  if (ad == nn::DType::F16) kernel += "_f16a";
  if (bd == nn::DType::F16) kernel += "_f16b";
  CheckResult r{kernel, "M=127 N=65 K=33", 0, kTol, false, {}};
  double scale = 0;
  for (float v : want) scale = std::max(scale, double(std::fabs(v)));
  r.error = max_relative_error(nn::download_floats(ctx, gc, want.size(), nn::DType::F32), want, std::max(scale, 1e-30));
  r.passed = r.error <= r.tolerance;
  if (!r.passed) r.detail = "max error relative to max |C| above tolerance";
  out.push_back(r);
}
}  // namespace

void check_gemm(gpu::Context& ctx, Results& out) {
  const bool f16 = ctx.info().storage_16bit;
  for (nn::GemmForm form : {nn::GemmForm::NN, nn::GemmForm::NT, nn::GemmForm::TN}) {
    check_one(ctx, form, nn::DType::F32, nn::DType::F32, out);
    if (f16) {
      check_one(ctx, form, nn::DType::F16, nn::DType::F32, out);
      check_one(ctx, form, nn::DType::F32, nn::DType::F16, out);
    }
  }
}

}  // namespace focustune::selfcheck
