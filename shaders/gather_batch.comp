#version 450
// Gathers training instances from one chunk of the training buffer into contiguous batch
// tensors: for each pair (source index, batch slot), the instance's feature row, target pixel and
// visit index. One invocation per (pair, channel), so neighbouring invocations copy neighbouring
// channels of one row; the channel-0 invocation also copies the pixel and the visit. Source
// indices past the chunk's capacity are clamped (a bad index never reads outside the binding);
// pairs whose slot is past the batch are skipped (clamping them would race on one slot).
//! variant gather_batch_f32:
//! variant gather_batch_f16: IN_FP16 OUT_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(std430, binding = 0) readonly buffer SF { IN_T src_features[]; };
layout(std430, binding = 1) readonly buffer SP { float src_pixels[]; };
layout(std430, binding = 2) readonly buffer SV { uint src_visits[]; };
layout(std430, binding = 3) readonly buffer Pairs { uint pairs[]; };  // (source index, batch slot)
layout(std430, binding = 4) writeonly buffer DF { OUT_T dst_features[]; };
layout(std430, binding = 5) writeonly buffer DP { float dst_pixels[]; };
layout(std430, binding = 6) writeonly buffer DV { uint dst_visits[]; };
#include "push_constants/gather_batch.h"

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.count * p.channels) return;
  const uint pair = i / p.channels, ch = i - pair * p.channels;
  const uint src = min(pairs[p.pairs_first + 2u * pair], p.capacity - 1u);
  const uint dst = pairs[p.pairs_first + 2u * pair + 1u];
  if (dst >= p.slots) return;
  dst_features[p.dst_features_first + dst * p.channels + ch] = src_features[p.src_features_first + src * p.channels + ch];
  if (ch == 0u) {
    dst_pixels[p.dst_pixels_first + 2u * dst] = src_pixels[p.src_pixels_first + 2u * src];
    dst_pixels[p.dst_pixels_first + 2u * dst + 1u] = src_pixels[p.src_pixels_first + 2u * src + 1u];
    dst_visits[p.dst_visits_first + dst] = src_visits[p.src_visits_first + src];
  }
}
