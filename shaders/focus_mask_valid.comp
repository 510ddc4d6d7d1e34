#version 450
// FocusTune's focus mask, step 2 of 2: allowed[cell] = (uniform or hit[cell]) and valid(cell), in
// place. A cell's validity is the warp's validity mask at the cell's centre pixel (8x + 4, 8y + 4)
// (docs/method.md#focus-sampling): that pixel is where its training target lies. A centre outside
// the warped image (the last row or column when a side is not a multiple of 8) has no mask sample
// and counts as invalid.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) readonly buffer Validity { float validity[]; };  // width x height, 1 = inside the source
layout(std430, binding = 1) buffer Mask { uint mask[]; };                    // hit in, allowed out
#include "push_constants/focus_mask_valid.h"

void main() {
  const uint c = flat_invocation_index();
  if (c >= p.cells) return;
  const uint px = 8u * (c % p.cells_x) + 4u, py = 8u * (c / p.cells_x) + 4u;
  const bool valid = px < p.width && py < p.height && validity[p.validity_first + py * p.width + px] > 0.5;
  const bool focus = p.uniform_sampling != 0u || mask[p.mask_first + c] != 0u;
  mask[p.mask_first + c] = valid && focus ? 1u : 0u;
}
