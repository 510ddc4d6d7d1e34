#include "cpu_reference/gemm.h"

#include <algorithm>

#include "common/error.h"

namespace focustune::cpu_reference {

void gemm(nn::GemmForm form, uint32_t m, uint32_t n, uint32_t k, const std::vector<float>& a, uint32_t lda,
          const std::vector<float>& b, uint32_t ldb, std::vector<float>& c, uint32_t ldc,
          const std::vector<float>& bias, bool relu, bool accumulate) {
  const bool a_km = form == nn::GemmForm::TN, b_nk = form == nn::GemmForm::NT;
  if (lda == 0) lda = a_km ? m : k;
  if (ldb == 0) ldb = b_nk ? k : n;
  if (ldc == 0) ldc = n;
  if (m == 0 || n == 0 || k == 0) return;
  const size_t a_need = size_t(a_km ? k - 1 : m - 1) * lda + (a_km ? m : k);
  const size_t b_need = size_t(b_nk ? n - 1 : k - 1) * ldb + (b_nk ? k : n);
  if (a.size() < a_need || b.size() < b_need || c.size() < size_t(m - 1) * ldc + n ||
      (!bias.empty() && bias.size() < n))
    fail(ErrorCode::InvalidArgument, "cpu_reference::gemm: a vector is smaller than its view");
  for (uint32_t i = 0; i < m; ++i)
    for (uint32_t j = 0; j < n; ++j) {
      double s = 0;
      for (uint32_t p = 0; p < k; ++p) {
        const float av = a_km ? a[size_t(p) * lda + i] : a[size_t(i) * lda + p];
        const float bv = b_nk ? b[size_t(j) * ldb + p] : b[size_t(p) * ldb + j];
        s += double(av) * double(bv);
      }
      if (!bias.empty()) s += bias[j];
      if (relu) s = std::max(s, 0.0);
      float& out = c[size_t(i) * ldc + j];
      out = accumulate ? float(double(out) + s) : float(s);
    }
}

}  // namespace focustune::cpu_reference
