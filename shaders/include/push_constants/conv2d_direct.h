// The push constants of shaders/conv2d_direct.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_CONV2D_DIRECT_H
#define FOCUSTUNE_PUSH_CONSTANTS_CONV2D_DIRECT_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(Conv2dDirectPush)
  FT_UINT(batch) FT_UINT(cin) FT_UINT(h) FT_UINT(w)
  FT_UINT(cout) FT_UINT(ho) FT_UINT(wo)
  FT_UINT(kh) FT_UINT(kw) FT_UINT(sy) FT_UINT(sx)
  FT_UINT(pad_y) FT_UINT(pad_x)
  FT_UINT(relu) FT_UINT(has_bias)
  FT_UINT(tiles_m) FT_UINT(tiles_n)
FT_END_PUSH_CONSTANTS(Conv2dDirectPush)

#endif
