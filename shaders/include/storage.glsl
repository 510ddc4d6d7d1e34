// Element types of storage buffers. A kernel built with -DIN_FP16 reads fp16 storage
// (GL_EXT_shader_16bit_storage; no fp16 arithmetic needed): values are widened to fp32 on load
// and all arithmetic is fp32. Include after common.glsl.
#extension GL_EXT_shader_16bit_storage : require
#extension GL_EXT_shader_explicit_arithmetic_types_float16 : enable

#ifdef IN_FP16
#define IN_T float16_t
#else
#define IN_T float
#endif

#ifdef OUT_FP16
#define OUT_T float16_t
#else
#define OUT_T float
#endif
