// The push constants of shaders/resize_bilinear.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_RESIZE_BILINEAR_H
#define FOCUSTUNE_PUSH_CONSTANTS_RESIZE_BILINEAR_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(ResizeBilinearPush)
  FT_UINT(planes)
  FT_UINT(in_h)
  FT_UINT(in_w)
  FT_UINT(out_h)
  FT_UINT(out_w)
  FT_FLOAT(scale_y)  // in_h / out_h, computed in fp32 on the host as PyTorch does
  FT_FLOAT(scale_x)
  FT_UINT(in_base)   // element offsets of the tensors in their bindings
  FT_UINT(out_base)
FT_END_PUSH_CONSTANTS(ResizeBilinearPush)

#endif
