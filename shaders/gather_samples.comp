#version 450
// Copies the sampled cells of one visit into the training buffer: per instance the C features
// of its cell (from the backbone's C x cells map) and its target, three 32-bit words: the target
// pixel (the cell centre (8x + 4, 8y + 4) of the warped image, two fp32) and the visit index (into
// the per-visit pose and intrinsics table). Recorded before the host knows how many samples the
// visit got, so it reads the count that sample_cells.comp wrote (draws[1]) and skips the rest.
//! variant gather_samples_f32:
//! variant gather_samples_f16: IN_FP16 OUT_FP16
//! variant gather_samples_f32_f16: OUT_FP16
//! variant gather_samples_f16_f32: IN_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(std430, binding = 0) readonly buffer Features { IN_T features[]; };
layout(std430, binding = 1) readonly buffer Draws { uint draws[]; };  // {allowed, written, cells...}
layout(std430, binding = 2) writeonly buffer OutFeatures { OUT_T out_features[]; };
layout(std430, binding = 3) writeonly buffer OutTargets { uint out_targets[]; };  // x, y (fp32 bits), visit
#include "push_constants/gather_samples.h"

void main() {
  const uint t = flat_invocation_index();
  const uint i = t / p.channels, k = t - i * p.channels;
  if (i >= p.count) return;
  const uint s = p.first_sample + i;
  if (s >= draws[p.draws_first + 1u]) return;
  const uint cell = draws[p.draws_first + 2u + s];
  out_features[p.out_features_first + t] = OUT_T(float(features[p.features_first + k * p.cells + cell]));
  if (k == 0u) {
    const uint at = p.out_targets_first + 3u * i;
    out_targets[at] = floatBitsToUint(float(8u * (cell % p.cells_x) + 4u));
    out_targets[at + 1u] = floatBitsToUint(float(8u * (cell / p.cells_x) + 4u));
    out_targets[at + 2u] = p.visit;
  }
}
