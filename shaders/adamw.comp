#version 450
// One AdamW step over a flat fp32 parameter vector (PyTorch's torch.optim.AdamW, as
// src/cpu_reference/adamw.cpp writes it):
//   p <- p (1 - lr wd);  m <- b1 m + (1 - b1) g;  v <- b2 v + (1 - b2) g^2
//   p <- p - lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
// The host folds the learning rate and the bias corrections into `decay`, `step_size` and
// `inv_sqrt_c2` (computed in double), so the kernel needs no step count. adamw_q4 takes a quad of
// parameters per invocation (see relu_backward.comp). A dispatch may update a part of the vector
// (`first`, `n`): a tuned backbone tail steps at its own learning rate.
//! variant adamw:
//! variant adamw_q4: QUADS
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"
#include "quads.glsl"

layout(std430, binding = 0) buffer P { F32_Q param[]; };
layout(std430, binding = 1) buffer M { F32_Q m1[]; };
layout(std430, binding = 2) buffer V { F32_Q m2[]; };
layout(std430, binding = 3) readonly buffer G { F32_Q grad[]; };
#include "push_constants/adamw.h"

void main() {
  const uint k = flat_invocation_index();
  if (k >= p.n) return;
  const uint i = p.first + k;
  const F32_Q g = grad[i];
  const F32_Q m = p.beta1 * m1[i] + (1.0 - p.beta1) * g;
  const F32_Q v = p.beta2 * m2[i] + (1.0 - p.beta2) * g * g;
  m1[i] = m;
  m2[i] = v;
  param[i] = param[i] * p.decay - p.step_size * m / (sqrt(v) * p.inv_sqrt_c2 + p.eps);
}
