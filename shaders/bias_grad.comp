#version 450
// Column sums of a row-major [rows x cols] matrix: the bias gradients, sum over the batch of
// d out [batch x out]. Work group (column tile, row chunk) sums `chunk_rows` rows of
// gl_WorkGroupSize.x columns: its gl_WorkGroupSize.y lanes of each column take every y-th row
// (neighbouring invocations read neighbouring columns), then fold in a shared-memory tree. It
// writes y[chunk * cols + col]; the host repeats the pass on those partial sums until one row is
// left. The order of additions is fixed, so the result is bit-reproducible.
//! variant bias_grad:
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) writeonly buffer Y { float y[]; };
#include "push_constants/bias_grad.h"

shared float partial[gl_WorkGroupSize.y][gl_WorkGroupSize.x];

void main() {
  const uint lx = gl_LocalInvocationID.x, ly = gl_LocalInvocationID.y;
  const uint col = gl_WorkGroupID.x * gl_WorkGroupSize.x + lx;
  const uint begin = gl_WorkGroupID.y * p.chunk_rows;
  const uint end = min(begin + p.chunk_rows, p.rows);
  float acc = 0.0;
  if (col < p.cols)
    for (uint r = begin + ly; r < end; r += gl_WorkGroupSize.y) acc += x[p.x_first + r * p.cols + col];
  partial[ly][lx] = acc;
  barrier();
  // Tree over y for any group height (not only powers of two).
  uint s = 1u;
  while (s < gl_WorkGroupSize.y) s <<= 1u;
  for (s >>= 1u; s > 0u; s >>= 1u) {
    if (ly < s && ly + s < gl_WorkGroupSize.y) partial[ly][lx] += partial[ly + s][lx];
    barrier();
  }
  if (ly == 0u && col < p.cols) y[p.y_first + gl_WorkGroupID.y * p.cols + col] = partial[0][lx];
}
