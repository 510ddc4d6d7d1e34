#version 450
// 2D convolution computed directly, without shared memory: every layer on CPU drivers (lavapipe
// turns each shared-memory access into a loop over its SIMD lanes) and, elsewhere, layers where
// a GEMM tile would waste most of its work (few output channels, as in the XFeat stem and the ACE
// encoder's first layer); conv2d_default_tiling() has the measurements. Every invocation owns PX
// output pixels (WG apart, so neighbouring lanes read and write neighbouring pixels) and CO
// output channels, all in registers. The weights an invocation reads
// depend only on its work group, never on the lane, so all lanes read the same weight at once:
// a broadcast on GPUs. Activations and weights are read through uniform texel buffers: lavapipe
// turns every storage-buffer access into a loop over its SIMD lanes, while a texel fetch gathers
// the lanes' values in one go (bench xfeat_, with the cores shared: 24 -> 24 at 120x160
// 40 -> 19 ms, 64 -> 64 at 60x80 72 -> 32 ms, 1 -> 4 at 480x640 16.5 -> 9.5 ms).
//
// CO and PX stay at or below 32: loops with more iterations are not unrolled by every compiler
// (Mesa's NIR stops at 32), and a register array indexed in a loop that is not unrolled lives in
// memory, which costs several times the arithmetic.
//
// Activations NCHW (fp32 or fp16 texels, as the host's view says), weights [Cout][Cin][KH][KW]
// (fp32 texels, one value or, with WQ = 4, a quad of k each) and bias fp32. Kernel size and stride are specialization constants so that the
// tap loops have constant trip counts.
//! variant conv2d_direct_f32:
//! variant conv2d_direct_f16: IN_FP16 OUT_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(constant_id = 3) const uint CO = 8;  // output channels per invocation
layout(constant_id = 4) const uint PX = 4;  // output pixels per invocation
layout(constant_id = 5) const uint KH = 3;
layout(constant_id = 6) const uint KW = 3;
layout(constant_id = 7) const uint SY = 1;
layout(constant_id = 8) const uint SX = 1;
layout(constant_id = 9) const uint WQ = 1;  // weights per texel: 1 (R32F view) or 4 (RGBA32F)

const uint KK = KH * KW;

layout(binding = 0) uniform samplerBuffer x;
layout(binding = 1) uniform samplerBuffer wt;
layout(std430, binding = 2) readonly buffer Bias { float bias[]; };
layout(std430, binding = 3) writeonly buffer Y { OUT_T y[]; };
#include "push_constants/conv2d_direct.h"

void main() {
  const uint WG = gl_WorkGroupSize.x;  // set by the host; never assumed to match a subgroup
  const uint l = gl_LocalInvocationID.x;
  uint g = flat_workgroup_index();
  if (g >= p.batch * p.tiles_m * p.tiles_n) return;  // folded dispatch overshoot; no barriers here
  const uint tile_n = g % p.tiles_n;
  g /= p.tiles_n;
  const uint tile_m = g % p.tiles_m;
  const uint img = g / p.tiles_m;

  const uint hw = p.h * p.w, hwo = p.ho * p.wo;
  const uint K = p.cin * KK;
  const uint co0 = tile_m * CO;
  const uint x_base = img * p.cin * hw;

  int iy0[PX], ix0[PX];
  for (uint j = 0; j < PX; ++j) {
    const uint pix = tile_n * WG * PX + j * WG + l;
    const uint oy = pix / p.wo, ox = pix % p.wo;
    iy0[j] = pix < hwo ? int(oy * SY) - int(p.pad_y) : -(1 << 28);
    ix0[j] = int(ox * SX) - int(p.pad_x);
  }

  float acc[CO][PX];
  for (uint c = 0; c < CO; ++c)
    for (uint j = 0; j < PX; ++j) acc[c][j] = 0.0;

  // Rows past Cout read the last channel's weights (uniform, in bounds) and are never stored.
  uint wrow[CO];
  for (uint c = 0; c < CO; ++c) wrow[c] = min(co0 + c, p.cout - 1) * K;

  if (WQ == 4u) {
    // Weights as quads of k (the host's view is RGBA32F, and K % 4 == 0): four taps per pass,
    // a quarter of the weight fetches; taps are taken in k order, as below.
    for (uint k0 = 0; k0 < K; k0 += 4u) {
      float v[4][PX];
      for (uint t = 0; t < 4u; ++t) {
        const uint k = k0 + t, ci = k / KK, tap = k % KK;
        const int ky = int(tap / KW), kx = int(tap % KW);
        const uint xc = x_base + ci * hw;
        for (uint j = 0; j < PX; ++j) {
          const int iy = iy0[j] + ky, ix = ix0[j] + kx;
          const bool ok = uint(iy) < p.h && uint(ix) < p.w;
          v[t][j] = texelFetch(x, int(ok ? xc + uint(iy) * p.w + uint(ix) : 0)).x;
          if (!ok) v[t][j] = 0.0;
        }
      }
      vec4 wq[CO];
      for (uint c = 0; c < CO; ++c) wq[c] = texelFetch(wt, int((wrow[c] + k0) / 4u));
      for (uint c = 0; c < CO; ++c)
        for (uint j = 0; j < PX; ++j)
          for (uint t = 0; t < 4u; ++t) acc[c][j] = fma(wq[c][t], v[t][j], acc[c][j]);
    }
  } else {
    for (uint ci = 0; ci < p.cin; ++ci) {
      const uint xc = x_base + ci * hw;
      for (uint ky = 0; ky < KH; ++ky) {
        // A row of taps per pass over the register tile, the tap innermost: each accumulator is
        // read and written once per row, not once per tap (on a CPU the tile lives in stack
        // memory).
        float v[KW][PX], wv[KW][CO];
        for (uint kx = 0; kx < KW; ++kx) {
          for (uint j = 0; j < PX; ++j) {
            const int iy = iy0[j] + int(ky), ix = ix0[j] + int(kx);
            const bool ok = uint(iy) < p.h && uint(ix) < p.w;
            v[kx][j] = texelFetch(x, int(ok ? xc + uint(iy) * p.w + uint(ix) : 0)).x;
            if (!ok) v[kx][j] = 0.0;
          }
          const uint k = ci * KK + ky * KW + kx;
          for (uint c = 0; c < CO; ++c) wv[kx][c] = texelFetch(wt, int(wrow[c] + k)).x;
        }
        for (uint c = 0; c < CO; ++c)
          for (uint j = 0; j < PX; ++j)
            for (uint kx = 0; kx < KW; ++kx) acc[c][j] = fma(wv[kx][c], v[kx][j], acc[c][j]);
      }
    }
  }

  const uint y_base = img * p.cout * hwo;
  for (uint c = 0; c < CO; ++c) {
    const uint co = co0 + c;
    if (co >= p.cout) break;
    const float bv = p.has_bias != 0u ? bias[co] : 0.0;
    for (uint j = 0; j < PX; ++j) {
      const uint pix = tile_n * WG * PX + j * WG + l;
      if (pix >= hwo) continue;
      float r = acc[c][j] + bv;
      if (p.relu != 0u) r = max(r, 0.0);
      y[y_base + co * hwo + pix] = OUT_T(r);
    }
  }
}
