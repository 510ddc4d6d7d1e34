#version 450
// One pass of a segmented sum: the input is `rows` rows of `cols` values, each row cut into
// `chunks` segments of `per_group` values; work group (row, chunk) writes the sum of its segment
// to y[row * chunks + chunk], times `scale`. The host repeats the pass on its own output until
// one value per row remains, so a group's work stays bounded however long the rows are.
// Accumulation is fp32 (a short sequential run per invocation, then a tree): the error grows
// with the depth of the reduction, O(log n), not with n.
//! variant reduce_sum_f32:
//! variant reduce_sum_f16: IN_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"
#include "tree_reduce.glsl"

layout(std430, binding = 0) readonly buffer X { IN_T x[]; };
layout(std430, binding = 1) writeonly buffer Y { float y[]; };
#include "push_constants/reduce_sum.h"

shared float partial[gl_WorkGroupSize.x];

void main() {
  const uint g = flat_workgroup_index();
  const uint t = gl_LocalInvocationID.x;
  const bool in_range = g < p.rows * p.chunks;
  float acc = 0.0;
  if (in_range) {
    const uint row = g / p.chunks;
    const uint begin = (g - row * p.chunks) * p.per_group;
    const uint end = min(begin + p.per_group, p.cols);
    const uint base = p.in_base + row * p.cols;
    for (uint i = begin + t; i < end; i += gl_WorkGroupSize.x) acc += float(x[base + i]);
  }
  partial[t] = acc;
  barrier();
  for (uint s = tree_first_stride(); s > 0u; s >>= 1u) {
    if (t < s && t + s < gl_WorkGroupSize.x) partial[t] += partial[t + s];
    barrier();
  }
  if (in_range && t == 0u) y[p.out_base + g] = partial[0] * p.scale;
}
