// The push constants of shaders/gemm.comp and gemm_subgroup.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_GEMM_H
#define FOCUSTUNE_PUSH_CONSTANTS_GEMM_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(GemmPush)
  FT_UINT(m) FT_UINT(n) FT_UINT(k)
  FT_UINT(lda) FT_UINT(ldb) FT_UINT(ldc)
  // element offsets inside the bound ranges
  FT_UINT(a_first) FT_UINT(b_first) FT_UINT(c_first) FT_UINT(bias_first)
  FT_UINT(relu) FT_UINT(has_bias) FT_UINT(accumulate)
  FT_UINT(tiles_m) FT_UINT(tiles_n)
  // row_sums != 0: also the row sums of op(A), into C's binding from element sums_first
  FT_UINT(row_sums) FT_UINT(sums_first)
FT_END_PUSH_CONSTANTS(GemmPush)

#endif
