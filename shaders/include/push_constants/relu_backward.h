// The push constants of shaders/relu_backward.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_RELU_BACKWARD_H
#define FOCUSTUNE_PUSH_CONSTANTS_RELU_BACKWARD_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(ReluBackwardPush)
  FT_UINT(n)        // elements, or quads in the _q4 variants (as a_first)
  FT_UINT(a_first)
  FT_UINT(has_b)
  FT_UINT(has_mask)
FT_END_PUSH_CONSTANTS(ReluBackwardPush)

#endif
