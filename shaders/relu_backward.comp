#version 450
// y = mask * (a + b): the ReLU backward of the head's training step, d_in = (out > 0) * d_out
// (has_mask, no b), and its residual add in the forward pass where the input features are fp16
// and the skip is the identity, res = x + relu_out (no mask). a may be fp16 storage; b, the
// mask source and y are fp32. Unused bindings are bound to a valid range and never read.
// The _q4 variants take a quad of elements per invocation (the host picks them when n and a's
// first element are multiples of 4): on lavapipe every storage access is a loop over the SIMD
// lanes whatever its width, so a quad costs about what one element did.
//! variant relu_backward_f32:
//! variant relu_backward_f16: IN_FP16
//! variant relu_backward_q4_f32: QUADS
//! variant relu_backward_q4_f16: IN_FP16 QUADS
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"
#include "quads.glsl"

layout(std430, binding = 0) readonly buffer A { IN_Q a[]; };
layout(std430, binding = 1) readonly buffer B { F32_Q b[]; };
layout(std430, binding = 2) readonly buffer O { F32_Q o[]; };  // the forward output the mask comes from
layout(std430, binding = 3) writeonly buffer Y { F32_Q y[]; };
#include "push_constants/relu_backward.h"

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.n) return;
  F32_Q v = F32_Q(a[p.a_first + i]);
  if (p.has_b != 0u) v += b[i];
  // Same convention as the reference: the gradient is 0 where the ReLU output is <= 0 (a select,
  // not a product, so that inf or NaN gradients stay where the reference keeps them).
  if (p.has_mask != 0u) v = mix(F32_Q(0.0), v, POSITIVE(o[i]));
  y[i] = v;
}
