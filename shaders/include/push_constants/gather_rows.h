// The push constants of shaders/gather_rows.comp (layout.h: one definition for the shader and the
// host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_GATHER_ROWS_H
#define FOCUSTUNE_PUSH_CONSTANTS_GATHER_ROWS_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(GatherRowsPush)
  FT_UINT(count)  // pairs
  FT_UINT(width)  // elements per row
  FT_UINT(rows)   // rows in the source
  FT_UINT(slots)  // rows the destination holds
  // element offsets inside the bound ranges
  FT_UINT(src_first) FT_UINT(pairs_first) FT_UINT(dst_first)
FT_END_PUSH_CONSTANTS(GatherRowsPush)

#endif
