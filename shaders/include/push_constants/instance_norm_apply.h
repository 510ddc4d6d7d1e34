// The push constants of shaders/instance_norm_apply.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_INSTANCE_NORM_APPLY_H
#define FOCUSTUNE_PUSH_CONSTANTS_INSTANCE_NORM_APPLY_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(InstanceNormApplyPush)
  FT_UINT(total)
  FT_UINT(plane_size)
  FT_FLOAT(eps)
  FT_UINT(in_base)   // element offsets of input and output in their bindings
  FT_UINT(out_base)
FT_END_PUSH_CONSTANTS(InstanceNormApplyPush)

#endif
