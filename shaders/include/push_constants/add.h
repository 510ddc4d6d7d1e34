// The push constants of shaders/add.comp (layout.h: one definition for the shader and the host).
#ifndef FOCUSTUNE_PUSH_CONSTANTS_ADD_H
#define FOCUSTUNE_PUSH_CONSTANTS_ADD_H
#include "push_constants/layout.h"

FT_PUSH_CONSTANTS(AddPush)
  FT_UINT(n)  // elements, or quads in the _q4 variants
  FT_UINT(relu)
FT_END_PUSH_CONSTANTS(AddPush)

#endif
