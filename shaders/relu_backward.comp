#version 450
// y = mask * (a + b): the ReLU backward of the head's training step, d_in = (out > 0) * d_out
// (has_mask, no b), and its residual add in the forward pass where the input features are fp16
// and the skip is the identity, res = x + relu_out (no mask). a may be fp16 storage; b, the
// mask source and y are fp32. Unused bindings are bound to a valid range and never read.
//! variant relu_backward_f32:
//! variant relu_backward_f16: IN_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(std430, binding = 0) readonly buffer A { IN_T a[]; };
layout(std430, binding = 1) readonly buffer B { float b[]; };
layout(std430, binding = 2) readonly buffer O { float o[]; };  // the forward output the mask comes from
layout(std430, binding = 3) writeonly buffer Y { float y[]; };
layout(push_constant) uniform Push {
  uint n;
  uint a_first;
  uint has_b;
  uint has_mask;
} p;

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.n) return;
  float v = float(a[p.a_first + i]);
  if (p.has_b != 0u) v += b[i];
  // Same convention as the reference: the gradient is 0 where the ReLU output is <= 0.
  if (p.has_mask != 0u && !(o[i] > 0.0)) v = 0.0;
  y[i] = v;
}
