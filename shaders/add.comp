#version 450
// c[i] = a[i] + b[i], optionally followed by ReLU.
//! variant add_f32:
//! variant add_f16: IN_FP16 OUT_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(std430, binding = 0) readonly buffer A { IN_T a[]; };
layout(std430, binding = 1) readonly buffer B { IN_T b[]; };
layout(std430, binding = 2) writeonly buffer C { OUT_T c[]; };
layout(push_constant) uniform Push {
  uint n;
  uint relu;
} p;

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.n) return;
  float v = float(a[i]) + float(b[i]);
  if (p.relu != 0u) v = max(v, 0.0);
  c[i] = OUT_T(v);
}
