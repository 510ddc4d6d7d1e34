#version 450
// out[(c k + ky) k + kx][y][x] = in[c][y + ky - k/2][x + kx - k/2], zero outside the input: each
// cell's k x k patch as channels, in a convolution weight's [in][ky][kx] order, so that a
// convolution at a cell is one dot product with its flattened weight row (im2col). A tuned
// backbone tail (map --tune-backbone) reads these: its 3x3 layer becomes a linear layer of the
// head. The output may be a top-left crop of the input (XFeat's padded map cut back to
// ceil(H/8) x ceil(W/8)); the zeros are those of the convolution's padding, at the input's edge.
//! variant patches_f32:
//! variant patches_f16: IN_FP16 OUT_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(std430, binding = 0) readonly buffer X { IN_T x[]; };
layout(std430, binding = 1) writeonly buffer Y { OUT_T y[]; };
#include "push_constants/patches.h"

void main() {
  const uint i = flat_invocation_index();
  const uint plane_out = p.out_h * p.out_w;
  const uint kk = p.kernel * p.kernel;
  if (i >= p.channels * kk * plane_out) return;
  const uint plane = i / plane_out;  // (c k + ky) k + kx
  const uint r = i - plane * plane_out;
  const uint c = plane / kk, tap = plane - c * kk;
  const int half_k = int(p.kernel / 2u);
  const int sy = int(r / p.out_w) + int(tap / p.kernel) - half_k;
  const int sx = int(r % p.out_w) + int(tap % p.kernel) - half_k;
  float v = 0.0;
  if (sy >= 0 && sy < int(p.in_h) && sx >= 0 && sx < int(p.in_w))
    v = float(x[p.in_base + c * p.in_h * p.in_w + uint(sy) * p.in_w + uint(sx)]);
  y[p.out_base + i] = OUT_T(v);
}
