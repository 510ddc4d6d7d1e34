#version 450
// Copies the sampled cells of one visit into the training buffer: per instance the C features
// of its cell (from the backbone's C x cells map), the target pixel (the cell centre
// (8x + 4, 8y + 4) of the warped image) and the visit index (into the per-visit pose and
// intrinsics table). Recorded before the host knows how many samples the visit got, so it reads
// the count that sample_cells.comp wrote and skips the rest.
//! variant gather_samples_f32:
//! variant gather_samples_f16: IN_FP16 OUT_FP16
//! variant gather_samples_f32_f16: OUT_FP16
//! variant gather_samples_f16_f32: IN_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(std430, binding = 0) readonly buffer Features { IN_T features[]; };
layout(std430, binding = 1) readonly buffer Sampled { uint sampled[]; };
layout(std430, binding = 2) readonly buffer Counts { uint counts[]; };
layout(std430, binding = 3) writeonly buffer OutFeatures { OUT_T out_features[]; };
layout(std430, binding = 4) writeonly buffer OutPixels { float out_pixels[]; };
layout(std430, binding = 5) writeonly buffer OutVisits { uint out_visits[]; };
#include "push_constants/gather_samples.h"

void main() {
  const uint t = flat_invocation_index();
  const uint i = t / p.channels, k = t - i * p.channels;
  if (i >= p.count) return;
  const uint s = p.first_sample + i;
  if (s >= counts[p.counts_first + 1u]) return;
  const uint cell = sampled[p.sampled_first + s];
  out_features[p.out_features_first + t] = OUT_T(float(features[p.features_first + k * p.cells + cell]));
  if (k == 0u) {
    out_pixels[p.out_pixels_first + 2u * i] = float(8u * (cell % p.cells_x) + 4u);
    out_pixels[p.out_pixels_first + 2u * i + 1u] = float(8u * (cell / p.cells_x) + 4u);
    out_visits[p.out_visits_first + i] = p.visit;
  }
}
