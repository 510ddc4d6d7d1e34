// Element types for kernels with quad variants (-DQUADS): each invocation then loads and stores
// four consecutive elements as one vec4 (f16vec4 for fp16 storage). Include after storage.glsl.
#ifdef QUADS
#define F32_Q vec4
#ifdef IN_FP16
#define IN_Q f16vec4
#else
#define IN_Q vec4
#endif
#ifdef OUT_FP16
#define OUT_Q f16vec4
#else
#define OUT_Q vec4
#endif
#define POSITIVE(x) greaterThan(x, vec4(0.0))
#else
#define F32_Q float
#define IN_Q IN_T
#define OUT_Q OUT_T
#define POSITIVE(x) ((x) > 0.0)
#endif
