// The push constants of shaders/gather_samples.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_GATHER_SAMPLES_H
#define FOCUSTUNE_PUSH_CONSTANTS_GATHER_SAMPLES_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(GatherSamplesPush)
  FT_UINT(channels) FT_UINT(cells_x) FT_UINT(cells)
  // this dispatch copies samples first_sample .. first_sample + count - 1
  FT_UINT(first_sample) FT_UINT(count)
  FT_UINT(visit)
  // element offsets inside the bound ranges
  FT_UINT(features_first) FT_UINT(draws_first) FT_UINT(out_features_first) FT_UINT(out_targets_first)
FT_END_PUSH_CONSTANTS(GatherSamplesPush)

#endif
