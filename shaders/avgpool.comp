#version 450
// Average pooling, k x k window, stride s, no padding (torch.nn.AvgPool2d defaults): one
// invocation per output element of NCHW planes, fp32 accumulation.
//! variant avgpool_f32:
//! variant avgpool_f16: IN_FP16 OUT_FP16
//! variant avgpool_f32_f16: OUT_FP16
//! variant avgpool_f16_f32: IN_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(std430, binding = 0) readonly buffer X { IN_T x[]; };
layout(std430, binding = 1) writeonly buffer Y { OUT_T y[]; };
#include "push_constants/avgpool.h"

void main() {
  const uint i = flat_invocation_index();
  const uint plane_out = p.out_h * p.out_w;
  if (i >= p.planes * plane_out) return;
  const uint plane = i / plane_out;
  const uint r = i - plane * plane_out;
  const uint oy = r / p.out_w;
  const uint ox = r - oy * p.out_w;
  uint row = p.in_base + plane * p.in_h * p.in_w + oy * p.stride * p.in_w + ox * p.stride;
  float sum = 0.0;
  for (uint ky = 0; ky < p.kernel; ++ky, row += p.in_w)
    for (uint kx = 0; kx < p.kernel; ++kx) sum += float(x[row + kx]);
  y[p.out_base + i] = OUT_T(sum * p.inv_area);
}
