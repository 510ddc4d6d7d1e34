#version 450
// Bilinear resize of NCHW planes with PyTorch's align_corners = false convention:
// src = max((dst + 0.5) * in / out - 0.5, 0), the upper tap clamped at the border, no antialias.
// One invocation per output element; the same kernel up- and downsamples.
//! variant resize_bilinear_f32:
//! variant resize_bilinear_f16: IN_FP16 OUT_FP16
//! variant resize_bilinear_f32_f16: OUT_FP16
//! variant resize_bilinear_f16_f32: IN_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(std430, binding = 0) readonly buffer X { IN_T x[]; };
layout(std430, binding = 1) writeonly buffer Y { OUT_T y[]; };
#include "push_constants/resize_bilinear.h"

void main() {
  const uint i = flat_invocation_index();
  const uint plane_out = p.out_h * p.out_w;
  if (i >= p.planes * plane_out) return;
  const uint plane = i / plane_out;
  const uint r = i - plane * plane_out;
  const uint oy = r / p.out_w;
  const uint ox = r - oy * p.out_w;

  // precise: no fused multiply-add, so positions round exactly as PyTorch's fp32 code rounds them
  // (a fused one moves x ~ 640 by up to 2^-14, visible in the output at 1e-5).
  precise float sy = max((float(oy) + 0.5) * p.scale_y - 0.5, 0.0);
  precise float sx = max((float(ox) + 0.5) * p.scale_x - 0.5, 0.0);
  // sy >= 0, so the conversion truncates towards the floor; the min() only guards rounding.
  const uint y0 = min(uint(sy), p.in_h - 1u);
  const uint x0 = min(uint(sx), p.in_w - 1u);
  const uint y1 = min(y0 + 1u, p.in_h - 1u);
  const uint x1 = min(x0 + 1u, p.in_w - 1u);
  precise float ly = sy - float(y0);
  precise float lx = sx - float(x0);

  const uint base = p.in_base + plane * p.in_h * p.in_w;
  const uint r0 = base + y0 * p.in_w;
  const uint r1 = base + y1 * p.in_w;
  const float top = (1.0 - lx) * float(x[r0 + x0]) + lx * float(x[r0 + x1]);
  const float bottom = (1.0 - lx) * float(x[r1 + x0]) + lx * float(x[r1 + x1]);
  y[p.out_base + i] = OUT_T((1.0 - ly) * top + ly * bottom);
}
