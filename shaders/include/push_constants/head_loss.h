// The push constants of shaders/head_loss.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_HEAD_LOSS_H
#define FOCUSTUNE_PUSH_CONSTANTS_HEAD_LOSS_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(HeadLossPush)
  FT_UINT(batch)
  FT_UINT(homogeneous)
  FT_UINT(visit_count)  // rows in the table; indices beyond it are clamped (never read out of range)
  // element offsets inside the bound ranges: the batch's targets, the visit table, and the three
  // outputs in the one output binding
  FT_UINT(targets_first) FT_UINT(table_first)
  FT_UINT(d_raw_first) FT_UINT(scene_first) FT_UINT(stats_first)
  FT_FLOAT(beta) FT_FLOAT(inv_max_scale) FT_FLOAT(inv_min_scale)
  FT_FLOAT(mean_x) FT_FLOAT(mean_y) FT_FLOAT(mean_z)
  FT_FLOAT(width)  // dyntanh w
  FT_FLOAT(inv_batch)
  FT_FLOAT(depth_min) FT_FLOAT(depth_max) FT_FLOAT(max_error) FT_FLOAT(depth_target)
FT_END_PUSH_CONSTANTS(HeadLossPush)

#endif
