// The push constants of shaders/avgpool.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_AVGPOOL_H
#define FOCUSTUNE_PUSH_CONSTANTS_AVGPOOL_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(AvgpoolPush)
  FT_UINT(planes)
  FT_UINT(in_h)
  FT_UINT(in_w)
  FT_UINT(out_h)
  FT_UINT(out_w)
  FT_UINT(kernel)
  FT_UINT(stride)
  FT_FLOAT(inv_area)
  FT_UINT(in_base)   // element offsets of the tensors in their bindings
  FT_UINT(out_base)
FT_END_PUSH_CONSTANTS(AvgpoolPush)

#endif
