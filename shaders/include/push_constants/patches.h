// The push constants of shaders/patches.comp (layout.h: one definition for the shader and the
// host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_PATCHES_H
#define FOCUSTUNE_PUSH_CONSTANTS_PATCHES_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(PatchesPush)
  FT_UINT(channels)
  FT_UINT(in_h) FT_UINT(in_w)
  FT_UINT(out_h) FT_UINT(out_w)  // the cells written: the top-left out_h x out_w of the input's
  FT_UINT(kernel)                // kernel x kernel patch, centred (odd kernel)
  FT_UINT(in_base) FT_UINT(out_base)  // element offsets of the tensors in their bindings
FT_END_PUSH_CONSTANTS(PatchesPush)

#endif
