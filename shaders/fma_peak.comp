#version 450
// The device's practical fp32 peak, for the benchmarks' "fraction of peak" (bench/bench_peak.cpp,
// tools/gpu_check.sh): every invocation runs 8 independent vec4 multiply-add chains, enough to
// hide the FMA latency on any GPU, from registers only; 64 FLOPs a round. Vendors' peak figures
// assume a clock the device may not hold; this one is measured where the other kernels run.
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"

layout(std430, binding = 0) writeonly buffer Out { vec4 result[]; };
#include "push_constants/fma_peak.h"

void main() {
  const uint i = flat_invocation_index();
  if (i >= p.n) return;
  const float seed = float(i & 1023u) * 1e-3;
  vec4 a0 = vec4(seed), a1 = a0 + 0.1, a2 = a0 + 0.2, a3 = a0 + 0.3;
  vec4 a4 = a0 + 0.4, a5 = a0 + 0.5, a6 = a0 + 0.6, a7 = a0 + 0.7;
  const vec4 s = vec4(p.scale), c = vec4(0.25);
  for (uint k = 0u; k < p.iterations; ++k) {
    a0 = fma(a0, s, c); a1 = fma(a1, s, c); a2 = fma(a2, s, c); a3 = fma(a3, s, c);
    a4 = fma(a4, s, c); a5 = fma(a5, s, c); a6 = fma(a6, s, c); a7 = fma(a7, s, c);
  }
  // Written, so the compiler must keep every chain.
  result[i] = ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7));
}
