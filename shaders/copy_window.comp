#version 450
// out[p][y][x] = in[p][clamp(y + oy)][clamp(x + ox)] for every plane p: a window of each NCHW
// plane with edge replication outside the input. One kernel serves replicate-padding (window
// larger than the input: XFeat needs sizes divisible by 32) and cropping (window smaller).
//! variant copy_window_f32:
//! variant copy_window_f16: IN_FP16 OUT_FP16
//! variant copy_window_f32_f16: OUT_FP16
//! variant copy_window_f16_f32: IN_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(std430, binding = 0) readonly buffer X { IN_T x[]; };
layout(std430, binding = 1) writeonly buffer Y { OUT_T y[]; };
#include "push_constants/copy_window.h"

void main() {
  const uint i = flat_invocation_index();
  const uint plane_out = p.out_h * p.out_w;
  if (i >= p.planes * plane_out) return;
  const uint plane = i / plane_out;
  const uint r = i - plane * plane_out;
  const int row = int(r / p.out_w), col = int(r % p.out_w);
  const uint sy = uint(clamp(row + p.oy, 0, int(p.in_h) - 1));
  const uint sx = uint(clamp(col + p.ox, 0, int(p.in_w) - 1));
  y[p.out_base + i] = OUT_T(float(x[p.in_base + plane * p.in_h * p.in_w + sy * p.in_w + sx]));
}
