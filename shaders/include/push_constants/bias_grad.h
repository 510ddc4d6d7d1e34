// The push constants of shaders/bias_grad.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_BIAS_GRAD_H
#define FOCUSTUNE_PUSH_CONSTANTS_BIAS_GRAD_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(BiasGradPush)
  FT_UINT(rows)
  FT_UINT(cols)
  FT_UINT(chunk_rows)
  FT_UINT(x_first)
  FT_UINT(y_first)
FT_END_PUSH_CONSTANTS(BiasGradPush)

#endif
