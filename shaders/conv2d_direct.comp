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
// (fp32 texels, one value or, with WQ = 4, a quad of k each) and bias fp32.
//
// Only the register tile (CO x PX) and the weight texel (WQ) make a variant: kernel size and
// stride come as push constants and the taps are walked with counters, not divisions. Lavapipe
// compiles every variant with LLVM at its first dispatch (about 2 s each for the 32 x 8 tile), and
// with the kernel shape and stride as specialization constants XFeat's layers made 20 variants; the
// tap loop runs the same instructions either way, since k's trip count was never constant (Cin is
// a push constant) and the unrolled part is the register tile.
//! variant conv2d_direct_f32:
//! variant conv2d_direct_f16: IN_FP16 OUT_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(constant_id = 3) const uint CO = 8;  // output channels per invocation
layout(constant_id = 4) const uint PX = 4;  // output pixels per invocation
layout(constant_id = 5) const uint WQ = 1;  // weights per texel: 1 (R32F view) or 4 (RGBA32F)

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
  const uint K = p.cin * p.kh * p.kw;
  const uint co0 = tile_m * CO;
  const uint x_base = img * p.cin * hw;

  // Where each pixel's window starts; a pixel past the end gets a row no tap reaches.
  int iy0[PX], ix0[PX];
  for (uint j = 0; j < PX; ++j) {
    const uint pix = tile_n * WG * PX + j * WG + l;
    const uint oy = pix / p.wo, ox = pix % p.wo;
    iy0[j] = pix < hwo ? int(oy * p.sy) - int(p.pad_y) : -(1 << 28);
    ix0[j] = int(ox * p.sx) - int(p.pad_x);
  }

  float acc[CO][PX];
  for (uint c = 0; c < CO; ++c)
    for (uint j = 0; j < PX; ++j) acc[c][j] = 0.0;

  // Rows past Cout read the last channel's weights (uniform, in bounds) and are never stored.
  uint wrow[CO];
  for (uint c = 0; c < CO; ++c) wrow[c] = min(co0 + c, p.cout - 1) * K;

  // The tap k = (ci * KH + ky) * KW + kx, advanced one at a time. With WQ = 4 (the host's view is
  // RGBA32F, and K % 4 == 0) a pass takes four taps in k order against one weight quad per
  // channel: a quarter of the weight fetches, and each accumulator read and written once per
  // four multiply-adds (on a CPU the tile lives in stack memory).
  uint xc = x_base, ky = 0, kx = 0;
  for (uint k0 = 0; k0 < K; k0 += WQ) {
    float v[WQ][PX];
    for (uint t = 0; t < WQ; ++t) {
      for (uint j = 0; j < PX; ++j) {
        const int iy = iy0[j] + int(ky), ix = ix0[j] + int(kx);
        const bool ok = uint(iy) < p.h && uint(ix) < p.w;
        v[t][j] = texelFetch(x, int(ok ? xc + uint(iy) * p.w + uint(ix) : 0)).x;
        if (!ok) v[t][j] = 0.0;
      }
      if (++kx == p.kw) {
        kx = 0;
        if (++ky == p.kh) {
          ky = 0;
          xc += hw;
        }
      }
    }
    if (WQ == 4u) {
      vec4 wq[CO];
      for (uint c = 0; c < CO; ++c) wq[c] = texelFetch(wt, int((wrow[c] + k0) / 4u));
      for (uint c = 0; c < CO; ++c)
        for (uint j = 0; j < PX; ++j)
          for (uint t = 0; t < 4u; ++t) acc[c][j] = fma(wq[c][t], v[t][j], acc[c][j]);
    } else {
      float wv[CO];
      for (uint c = 0; c < CO; ++c) wv[c] = texelFetch(wt, int(wrow[c] + k0)).x;
      for (uint c = 0; c < CO; ++c)
        for (uint j = 0; j < PX; ++j) acc[c][j] = fma(wv[c], v[0][j], acc[c][j]);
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
