// The push constants of shaders/focus_mask_valid.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_FOCUS_MASK_VALID_H
#define FOCUSTUNE_PUSH_CONSTANTS_FOCUS_MASK_VALID_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(FocusMaskValidPush)
  FT_UINT(width) FT_UINT(height)
  FT_UINT(cells_x) FT_UINT(cells)
  FT_UINT(uniform_sampling)  // 1: every valid cell is allowed (plain ACE), the hits are ignored
  FT_UINT(validity_first) FT_UINT(mask_first)
FT_END_PUSH_CONSTANTS(FocusMaskValidPush)

#endif
