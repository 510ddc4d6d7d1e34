// The push constants of shaders/fma_peak.comp (layout.h: one definition for the shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_FMA_PEAK_H
#define FOCUSTUNE_PUSH_CONSTANTS_FMA_PEAK_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(FmaPeakPush)
  FT_UINT(iterations)  // rounds of the 8 vec4 multiply-add chains per invocation
  FT_UINT(n)           // invocations that run (the rest of the last group return)
  FT_FLOAT(scale)      // < 1, so the chains converge instead of overflowing
FT_END_PUSH_CONSTANTS(FmaPeakPush)

#endif
