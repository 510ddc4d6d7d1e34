#version 450
// y = (x - mean) / sqrt(var + eps) per plane, var the biased variance (M2 / count), from the
// moments instance_norm_stats.comp left, one per plane. One invocation per element.
//! variant instance_norm_apply_f32:
//! variant instance_norm_apply_f16: IN_FP16 OUT_FP16
//! variant instance_norm_apply_f32_f16: OUT_FP16
//! variant instance_norm_apply_f16_f32: IN_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"
#include "moments.glsl"

layout(std430, binding = 0) readonly buffer X { IN_T x[]; };
layout(std430, binding = 1) readonly buffer M { Moments stats[]; };
layout(std430, binding = 2) writeonly buffer Y { OUT_T y[]; };
#include "push_constants/instance_norm_apply.h"

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.total) return;
  const Moments m = stats[i / p.plane_size];
  // 1 / sqrt rather than inversesqrt: the latter may be 2 ulp off, sqrt is as exact as division.
  const float inv_std = 1.0 / sqrt(m.m2 / float(m.count) + p.eps);
  y[p.out_base + i] = OUT_T((float(x[p.in_base + i]) - m.mean) * inv_std);
}
