// The push constants of shaders/copy_window.comp (layout.h: one definition for the
// shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_COPY_WINDOW_H
#define FOCUSTUNE_PUSH_CONSTANTS_COPY_WINDOW_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(CopyWindowPush)
  FT_UINT(planes)
  FT_UINT(in_h) FT_UINT(in_w)
  FT_UINT(out_h) FT_UINT(out_w)
  FT_INT(oy) FT_INT(ox)  // window origin in the input
  FT_UINT(in_base) FT_UINT(out_base)  // element offsets of the tensors in their bindings
FT_END_PUSH_CONSTANTS(CopyWindowPush)

#endif
