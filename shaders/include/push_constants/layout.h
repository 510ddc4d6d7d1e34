// Push constants are defined once, in the headers of this folder, and read by both languages:
// the shader includes its header (GL_GOOGLE_include_directive) and gets its push-constant block
// `p`; the host includes the same header and gets a struct focustune::push_constants::Name with the same
// members in the same order, so neither can drift from the other. Every member is a 32-bit
// scalar (4-byte aligned in std430 and in C++ alike: no padding), and a block stays within the
// 128 bytes every Vulkan device allows. The host still checks each struct's size against the
// block the SPIR-V declares when it creates the pipeline (gpu/spirv_reflect.h).
//
//   FT_PUSH_CONSTANTS(GemmPush)
//     FT_UINT(m) FT_UINT(n)  // ...
//     FT_FLOAT(scale)
//   FT_END_PUSH_CONSTANTS(GemmPush)
#ifndef FOCUSTUNE_PUSH_CONSTANTS_LAYOUT_H
#define FOCUSTUNE_PUSH_CONSTANTS_LAYOUT_H

#ifdef __cplusplus
#include <cstdint>
#define FT_PUSH_CONSTANTS(Name) \
  namespace focustune::push_constants { \
  struct Name {
#define FT_UINT(member) uint32_t member;
#define FT_INT(member) int32_t member;
#define FT_FLOAT(member) float member;
#define FT_END_PUSH_CONSTANTS(Name)                                                   \
  }                                                                                   \
  ;                                                                                   \
  static_assert(sizeof(Name) <= 128, #Name ": push constants beyond the 128 bytes every device allows"); \
  }
#else
#define FT_PUSH_CONSTANTS(Name) layout(push_constant) uniform Name {
#define FT_UINT(member) uint member;
#define FT_INT(member) int member;
#define FT_FLOAT(member) float member;
#define FT_END_PUSH_CONSTANTS(Name) \
  }                                 \
  p;
#endif

#endif
