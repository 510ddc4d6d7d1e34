#version 450
// Draws the training samples of one visit (one augmented image) from its allowed feature cells,
// in one work group: (1) compact the allowed cells into a list, in cell order (each invocation
// takes one contiguous run of cells; one shared-memory scan of the run counts places the runs);
// (2) draw `samples` list elements: without replacement when the list holds at least `samples`
// cells (elements perm(0 .. samples-1) of a seeded random permutation of the list: a Feistel
// network with cycle walking, O(samples), no shuffle of the whole list), else with replacement
// (uniform draw mod n); none when no cell is allowed. Every draw is a function of
// (seed, stream, sample index) only (shaders/include/random.glsl), so the result is
// deterministic and src/cpu_reference/sample_cells.cpp reproduces it exactly.
// draws = {allowed cells, samples written, then the sampled cells}: the host reads the two counts
// back after the submit; one binding for both keeps the kernel within 4 storage buffers.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "random.glsl"

layout(std430, binding = 0) readonly buffer Mask { uint mask[]; };  // 1 = allowed
// Written and then read by other invocations of the group: coherent, ordered by
// memoryBarrierBuffer() + barrier().
layout(std430, binding = 1) coherent buffer List { uint list[]; };
layout(std430, binding = 2) writeonly buffer Draws { uint draws[]; };
#include "push_constants/sample_cells.h"

shared uint partial[gl_WorkGroupSize.x];

void main() {
  const uint L = gl_WorkGroupSize.x, lid = gl_LocalInvocationID.x;
  const uint per = (p.cells + L - 1u) / L;
  const uint begin = min(lid * per, p.cells), end = min(begin + per, p.cells);
  uint own = 0u;
  for (uint c = begin; c < end; ++c) own += mask[p.mask_first + c] != 0u ? 1u : 0u;
  partial[lid] = own;
  barrier();
  // Inclusive Hillis-Steele scan over the group (any size, no subgroup assumption).
  for (uint offset = 1u; offset < L; offset <<= 1u) {
    const uint add = lid >= offset ? partial[lid - offset] : 0u;
    barrier();
    partial[lid] += add;
    barrier();
  }
  uint pos = partial[lid] - own;
  const uint n = partial[L - 1u];
  for (uint c = begin; c < end; ++c)
    if (mask[p.mask_first + c] != 0u) list[p.list_first + pos++] = c;
  memoryBarrierBuffer();
  barrier();

  const uint written = n == 0u ? 0u : p.samples;
  if (lid == 0u) {
    draws[p.draws_first] = n;
    draws[p.draws_first + 1u] = written;
  }
  const uint key = rng32_key(p.seed, p.stream);
  for (uint s = lid; s < written; s += L) {
    const uint j = n >= p.samples ? rng32_permute(key, s, n) : rng32_draw(key, s) % n;
    draws[p.draws_first + 2u + s] = list[p.list_first + j];
  }
}
