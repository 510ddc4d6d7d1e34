// The push constants of shaders/conv2d_gemm.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_CONV2D_GEMM_H
#define FOCUSTUNE_PUSH_CONSTANTS_CONV2D_GEMM_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(Conv2dGemmPush)
  FT_UINT(batch) FT_UINT(cin) FT_UINT(h) FT_UINT(w)
  FT_UINT(cout) FT_UINT(ho) FT_UINT(wo)
  FT_UINT(stride_y) FT_UINT(stride_x) FT_UINT(pad_y) FT_UINT(pad_x)
  FT_UINT(relu) FT_UINT(has_bias)
  FT_UINT(tiles_m) FT_UINT(tiles_n)
FT_END_PUSH_CONSTANTS(Conv2dGemmPush)

#endif
