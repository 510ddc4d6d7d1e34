// The push constants of shaders/gather_batch.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_GATHER_BATCH_H
#define FOCUSTUNE_PUSH_CONSTANTS_GATHER_BATCH_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(GatherBatchPush)
  FT_UINT(count)     // pairs
  FT_UINT(channels)
  FT_UINT(capacity)  // instances in the chunk
  FT_UINT(slots)     // instances the batch tensors hold
  FT_UINT(src_features_first) FT_UINT(src_pixels_first) FT_UINT(src_visits_first) FT_UINT(pairs_first)
  FT_UINT(dst_features_first) FT_UINT(dst_pixels_first) FT_UINT(dst_visits_first)
FT_END_PUSH_CONSTANTS(GatherBatchPush)

#endif
