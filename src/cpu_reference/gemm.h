#pragma once
// CPU reference of nn::gemm (src/nn/ops/gemm.h): plain loops, double accumulation.
#include <cstdint>
#include <vector>

#include "nn/ops/gemm.h"

namespace focustune::cpu_reference {

// Applies C = (accumulate ? C : 0) + relu?(op(A) op(B) + bias) to `c` in place, with the same
// forms and row strides (0 = packed) as nn::GemmArgs. `bias` is n values or empty for none.
void gemm(nn::GemmForm form, uint32_t m, uint32_t n, uint32_t k, const std::vector<float>& a, uint32_t lda,
          const std::vector<float>& b, uint32_t ldb, std::vector<float>& c, uint32_t ldc,
          const std::vector<float>& bias, bool relu, bool accumulate);

}  // namespace focustune::cpu_reference
