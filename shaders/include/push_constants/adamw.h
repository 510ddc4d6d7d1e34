// The push constants of shaders/adamw.comp (layout.h: one definition for the shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_ADAMW_H
#define FOCUSTUNE_PUSH_CONSTANTS_ADAMW_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(AdamWPush)
  FT_UINT(n)  // parameters, or quads in adamw_q4
  FT_UINT(first)  // where they start in all four buffers, in the same units
  FT_FLOAT(decay)        // 1 - lr * weight_decay
  FT_FLOAT(beta1) FT_FLOAT(beta2)
  FT_FLOAT(step_size)    // lr / (1 - beta1^t)
  FT_FLOAT(inv_sqrt_c2)  // 1 / sqrt(1 - beta2^t)
  FT_FLOAT(eps)
FT_END_PUSH_CONSTANTS(AdamWPush)

#endif
