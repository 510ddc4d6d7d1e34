#version 450
// Per-plane moments for instance normalisation, in passes with bounded work per group (like
// reduce_sum.comp): `rows` planes of `cols` entries, each cut into `chunks` segments of
// `per_group` entries; work group (row, chunk) writes the moments of its segment to
// m_out[row * chunks + chunk]. The first pass reads the activations (Welford per invocation);
// the MERGE variant reads the previous pass's moments and merges them. Both finish with a tree
// of Chan merges in shared memory.
//! variant instance_norm_stats_f32:
//! variant instance_norm_stats_f16: IN_FP16
//! variant instance_norm_merge: MERGE
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"
#include "moments.glsl"
#include "tree_reduce.glsl"

#ifdef MERGE
layout(std430, binding = 0) readonly buffer X { Moments m_in[]; };
#else
layout(std430, binding = 0) readonly buffer X { IN_T x[]; };
#endif
layout(std430, binding = 1) writeonly buffer Y { Moments m_out[]; };
#include "push_constants/instance_norm_stats.h"

shared uint s_count[gl_WorkGroupSize.x];
shared float s_mean[gl_WorkGroupSize.x];
shared float s_m2[gl_WorkGroupSize.x];

void main() {
  const uint g = flat_workgroup_index();
  const uint t = gl_LocalInvocationID.x;
  const bool in_range = g < p.rows * p.chunks;
  Moments m = moments_empty();
  if (in_range) {
    const uint row = g / p.chunks;
    const uint begin = (g - row * p.chunks) * p.per_group;
    const uint end = min(begin + p.per_group, p.cols);
    const uint base = p.in_base + row * p.cols;
    for (uint i = begin + t; i < end; i += gl_WorkGroupSize.x) {
#ifdef MERGE
      m = moments_merge(m, m_in[base + i]);
#else
      m = moments_push(m, float(x[base + i]));
#endif
    }
  }
  s_count[t] = m.count;
  s_mean[t] = m.mean;
  s_m2[t] = m.m2;
  barrier();
  for (uint s = tree_first_stride(); s > 0u; s >>= 1u) {
    if (t < s && t + s < gl_WorkGroupSize.x) {
      const Moments a = Moments(s_count[t], s_mean[t], s_m2[t], 0.0);
      const Moments b = Moments(s_count[t + s], s_mean[t + s], s_m2[t + s], 0.0);
      const Moments c = moments_merge(a, b);
      s_count[t] = c.count;
      s_mean[t] = c.mean;
      s_m2[t] = c.m2;
    }
    barrier();
  }
  if (in_range && t == 0u) m_out[g] = Moments(s_count[0], s_mean[0], s_m2[0], 0.0);
}
