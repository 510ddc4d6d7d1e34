// The push constants of shaders/sample_cells.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_SAMPLE_CELLS_H
#define FOCUSTUNE_PUSH_CONSTANTS_SAMPLE_CELLS_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(SampleCellsPush)
  FT_UINT(cells) FT_UINT(samples)
  FT_UINT(seed) FT_UINT(stream)
  FT_UINT(mask_first) FT_UINT(list_first) FT_UINT(draws_first)
FT_END_PUSH_CONSTANTS(SampleCellsPush)

#endif
