// The push constants of shaders/instance_norm_stats.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_INSTANCE_NORM_STATS_H
#define FOCUSTUNE_PUSH_CONSTANTS_INSTANCE_NORM_STATS_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(InstanceNormStatsPush)
  FT_UINT(rows)
  FT_UINT(cols)
  FT_UINT(chunks)
  FT_UINT(per_group)
  FT_UINT(in_base)  // element offset of the input in its binding
FT_END_PUSH_CONSTANTS(InstanceNormStatsPush)

#endif
