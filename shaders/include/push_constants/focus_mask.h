// The push constants of shaders/focus_mask.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_FOCUS_MASK_H
#define FOCUSTUNE_PUSH_CONSTANTS_FOCUS_MASK_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(FocusMaskPush)
  // camera-from-world rotation, row by row
  FT_FLOAT(r00) FT_FLOAT(r01) FT_FLOAT(r02)
  FT_FLOAT(r10) FT_FLOAT(r11) FT_FLOAT(r12)
  FT_FLOAT(r20) FT_FLOAT(r21) FT_FLOAT(r22)
  FT_FLOAT(t0) FT_FLOAT(t1) FT_FLOAT(t2)
  FT_FLOAT(fx) FT_FLOAT(fy) FT_FLOAT(cx) FT_FLOAT(cy)
  FT_UINT(width) FT_UINT(height)    // of the warped image
  FT_UINT(cells_x) FT_UINT(cells_y)
  FT_FLOAT(radius) FT_FLOAT(radius2)  // radius2 = radius * radius, rounded once on the host
  FT_UINT(seeds)             // number of seed points
  // 0: seed i is point i (all visible); 1: seed i is point indices[index_first + i]
  FT_UINT(use_indices)
  FT_UINT(index_first) FT_UINT(hit_first)
FT_END_PUSH_CONSTANTS(FocusMaskPush)

#endif
