// The push constants of shaders/image_warp.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_IMAGE_WARP_H
#define FOCUSTUNE_PUSH_CONSTANTS_IMAGE_WARP_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(ImageWarpPush)
  FT_UINT(src_w) FT_UINT(src_h) FT_UINT(out_w) FT_UINT(out_h)
  // source = A * output + b (continuous pixel coordinates)
  FT_FLOAT(a00) FT_FLOAT(a01) FT_FLOAT(a10) FT_FLOAT(a11) FT_FLOAT(b0) FT_FLOAT(b1)
  FT_FLOAT(radius)
  FT_FLOAT(brightness) FT_FLOAT(contrast) FT_FLOAT(pivot)
  FT_FLOAT(out_offset) FT_FLOAT(out_scale)
  FT_UINT(luma)  // 0: mean of R, G, B (XFeat); 1: ITU-R 601 luma (PIL's convert("L"), ACE)
FT_END_PUSH_CONSTANTS(ImageWarpPush)

#endif
