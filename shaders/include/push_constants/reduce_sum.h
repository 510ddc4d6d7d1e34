// The push constants of shaders/reduce_sum.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_REDUCE_SUM_H
#define FOCUSTUNE_PUSH_CONSTANTS_REDUCE_SUM_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(ReduceSumPush)
  FT_UINT(rows)
  FT_UINT(cols)
  FT_UINT(chunks)     // segments per row
  FT_UINT(per_group)  // values per segment
  FT_FLOAT(scale)
  FT_UINT(in_base)   // element offsets of input and output in their bindings
  FT_UINT(out_base)
FT_END_PUSH_CONSTANTS(ReduceSumPush)

#endif
