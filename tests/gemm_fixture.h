// One GEMM case against the CPU reference (cpu_reference::gemm), for every test of the gemm kernels
// (test_gemm.cpp: default and forced shared-tile tilings; test_gemm_variants.cpp: the Subgroup
// kernel). The result is max |got - want| / max |want| over the whole of C's buffer, taken apart
// for C's part and the row sums' room after it (untouched unless the case asks for row sums).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <ostream>
#include <vector>

#include "common/numeric.h"
#include "cpu_reference/gemm.h"
#include "gpu_test.h"
#include "nn/ops/gemm.h"

namespace focustune::test {

struct GemmCase {
  nn::GemmForm form;
  uint32_t m, n, k;
  nn::DType a_dtype = nn::DType::F32, b_dtype = nn::DType::F32;
  bool bias = false, relu = false, accumulate = false;
  // Extra elements per row beyond the packed length (strided views) and leading elements before
  // each matrix in its buffer (ranges at offsets).
  uint32_t pad = 0, offset = 0;
  // Also the row sums of op(A) (GemmArgs::row_sums), in C's buffer right after C's rows.
  bool row_sums = false;
};

inline const char* gemm_form_name(nn::GemmForm f) {
  return f == nn::GemmForm::NN ? "NN" : f == nn::GemmForm::NT ? "NT" : "TN";
}

inline std::ostream& operator<<(std::ostream& os, const GemmCase& c) {
  return os << gemm_form_name(c.form) << " M" << c.m << " N" << c.n << " K" << c.k << " A"
            << nn::dtype_suffix(c.a_dtype) << " B" << nn::dtype_suffix(c.b_dtype) << (c.bias ? " bias" : "")
            << (c.relu ? " relu" : "") << (c.accumulate ? " acc" : "") << (c.row_sums ? " rowsums" : "") << " pad"
            << c.pad << " offset" << c.offset;
}

class GemmFixture : public GpuTest {
 protected:
  // Inputs U(-1, 1) from seeds seed..seed+3 (A, B, bias, initial C); fp16 inputs are rounded on
  // the host first, so the reference sees what the kernel reads. `inspect` sees the arguments
  // just before the dispatch (e.g. to check which kernel applies to them).
  double run(const GemmCase& c, const nn::GemmTiling* tiling = nullptr, uint32_t seed = 1,
             const std::function<void(const nn::GemmArgs&)>& inspect = {}) {
    const bool a_km = c.form == nn::GemmForm::TN, b_nk = c.form == nn::GemmForm::NT;
    const uint32_t a_rows = a_km ? c.k : c.m, a_cols = a_km ? c.m : c.k;
    const uint32_t b_rows = b_nk ? c.n : c.k, b_cols = b_nk ? c.k : c.n;
    const uint32_t lda = a_cols + c.pad, ldb = b_cols + c.pad, ldc = c.n + c.pad;
    // The whole buffer is random, padding included, so a kernel reading a stride's gap or the
    // leading elements shows up as an error.
    auto a = random_vector(c.offset + size_t(a_rows) * lda, seed);
    auto b = random_vector(c.offset + size_t(b_rows) * ldb, seed + 1);
    if (c.a_dtype == nn::DType::F16) a = round_to_half(a);
    if (c.b_dtype == nn::DType::F16) b = round_to_half(b);
    const auto bias = c.bias ? random_vector(c.n, seed + 2) : std::vector<float>{};
    // C's buffer: `offset` leading floats, C's rows, then room for the row sums (random too, so
    // sums written where they should not be show up).
    const size_t c_end = c.offset + size_t(c.m) * ldc;
    const auto c0 = random_vector(c_end + c.m, seed + 3);

    std::vector<float> want = c0;
    {
      const std::vector<float> av(a.begin() + c.offset, a.end()), bv(b.begin() + c.offset, b.end());
      std::vector<float> cv(want.begin() + c.offset, want.begin() + c_end);
      cpu_reference::gemm(c.form, c.m, c.n, c.k, av, lda, bv, ldb, cv, ldc, bias, c.relu, c.accumulate);
      std::copy(cv.begin(), cv.end(), want.begin() + c.offset);
    }

    // Row sums in double straight from A's storage: op(A)[m,k] is a[k * lda + m] for TN, else
    // a[m * lda + k].
    for (uint32_t m = 0; m < c.m && c.row_sums; ++m) {
      double sum = c.accumulate ? c0[c_end + m] : 0.0;
      for (uint32_t k = 0; k < c.k; ++k) sum += a[c.offset + (a_km ? size_t(k) * lda + m : size_t(m) * lda + k)];
      want[c_end + m] = float(sum);
    }

    gpu::Buffer ga = upload(a, c.a_dtype), gb = upload(b, c.b_dtype), gc = upload(c0);
    gpu::Buffer gbias = c.bias ? upload(bias) : gpu::Buffer{};
    nn::GemmArgs g;
    g.form = c.form;
    g.m = c.m;
    g.n = c.n;
    g.k = c.k;
    g.lda = c.pad ? lda : 0;
    g.ldb = c.pad ? ldb : 0;
    g.ldc = c.pad ? ldc : 0;
    g.a_dtype = c.a_dtype;
    g.b_dtype = c.b_dtype;
    g.a = {&ga, c.offset * nn::dtype_bytes(c.a_dtype)};
    g.b = {&gb, c.offset * nn::dtype_bytes(c.b_dtype)};
    if (c.bias) g.bias = {&gbias};
    g.c = {&gc, c.offset * 4ull, (c_end - c.offset) * 4ull};
    if (c.row_sums) g.row_sums = {&gc, c_end * 4ull, c.m * 4ull};
    g.relu = c.relu;
    g.accumulate = c.accumulate;
    if (inspect) inspect(g);
    gpu::Stream s(ctx());
    nn::gemm(s, g, tiling);
    s.submit();
    // The whole of C is compared: elements outside the view (gaps, leading) must be untouched.
    // Sums and C have different scales (K terms against K products), so each is judged on its own.
    const std::vector<float> got = download(gc, want.size());
    const auto error = [&](size_t begin, size_t end) {
      const std::vector<float> g(got.begin() + begin, got.begin() + end), w(want.begin() + begin, want.begin() + end);
      double scale = 0;
      for (float v : w) scale = std::max(scale, double(std::fabs(v)));
      return max_relative_error(g, w, std::max(scale, 1e-30));
    };
    return std::max(error(0, c_end), error(c_end, want.size()));
  }
};

}  // namespace focustune::test
