#version 450
// c[i] = a[i] + b[i], optionally followed by ReLU. The _q4 variants take a quad of elements per
// invocation (see relu_backward.comp).
//! variant add_f32:
//! variant add_f16: IN_FP16 OUT_FP16
//! variant add_q4_f32: QUADS
//! variant add_q4_f16: IN_FP16 OUT_FP16 QUADS
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"
#include "quads.glsl"

layout(std430, binding = 0) readonly buffer A { IN_Q a[]; };
layout(std430, binding = 1) readonly buffer B { IN_Q b[]; };
layout(std430, binding = 2) writeonly buffer C { OUT_Q c[]; };
#include "push_constants/add.h"

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.n) return;
  F32_Q v = F32_Q(a[i]) + F32_Q(b[i]);
  if (p.relu != 0u) v = max(v, F32_Q(0.0));
  c[i] = OUT_Q(v);
}
