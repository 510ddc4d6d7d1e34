#version 450
// 2D convolution as an implicit GEMM, per image of the batch:
//   Y[co, pix] = bias[co] + sum_k W[co, k] * col(X)[k, pix],  k = (ci, ky, kx),  pix = (oy, ox),
// where col(X) (im2col) is never stored: each K step gathers a BK x BN slice of it straight into
// shared memory, next to a BM x BK slice of the weights. Every invocation then accumulates a
// TM x TN register micro-tile in fp32.
//
// Shared memory is read as vec4 (128-bit loads on GPUs; on lavapipe, which turns every shared or
// storage access into a loop over its SIMD lanes, one loop fetches four values instead of one).
// An invocation owns quads of rows and columns interleaved with its neighbours' ((i4 * TY + ty) * 4
// + q), so neighbouring invocations read neighbouring vec4s and store neighbouring pixels.
//
// Activations NCHW (fp32 or fp16 storage), weights [Cout][Cin][KH][KW] and bias fp32.
// The kernel size is a specialization constant so that splitting k into (ci, ky, kx) is a
// division by a constant, not a runtime division.
//! variant conv2d_gemm_f32:
//! variant conv2d_gemm_f16: IN_FP16 OUT_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

layout(constant_id = 3) const uint BM = 64;  // output channels per work group
layout(constant_id = 4) const uint BN = 64;  // output pixels per work group
layout(constant_id = 5) const uint BK = 16;  // reduction slice per shared-memory step
layout(constant_id = 6) const uint TM = 8;   // micro-tile rows per invocation, a multiple of 4
layout(constant_id = 7) const uint TN = 8;   // micro-tile columns per invocation, a multiple of 4
layout(constant_id = 8) const uint KH = 3;
layout(constant_id = 9) const uint KW = 3;

// The host sets local_size_x = (BM / TM) * (BN / TN), y = z = 1, and checks the divisibility.
const uint TX = BN / TN;
const uint TY = BM / TM;
const uint WG = TX * TY;
const uint KK = KH * KW;
const uint BM4 = BM / 4, BN4 = BN / 4, TM4 = TM / 4, TN4 = TN / 4;
// One vec4 of padding per weight-tile row: the tile is written with kk fastest, which would
// otherwise put a whole warp's stores into one bank on GPUs.
const uint AS4 = BM4 + 1;
const uint A_SLOTS = (BK * BM4 + WG - 1) / WG;  // weight quads each invocation stages per step
const uint B_SLOTS = (BK * BN4 + WG - 1) / WG;  // im2col quads each invocation stages per step

layout(std430, binding = 0) readonly buffer X { IN_T x[]; };
layout(std430, binding = 1) readonly buffer Wt { float wt[]; };
layout(std430, binding = 2) readonly buffer Bias { float bias[]; };
layout(std430, binding = 3) writeonly buffer Y { OUT_T y[]; };
#include "push_constants/conv2d_gemm.h"

shared vec4 sA[BK * AS4];  // [kk][m / 4]
shared vec4 sB[BK * BN4];  // [kk][n / 4]

const int kFar = -(1 << 28);  // an input row no tap reaches: marks pixels past the end

void main() {
  const uint l = gl_LocalInvocationID.x;
  // A folded dispatch may carry a few groups past the end: they run with everything masked
  // instead of returning, because every invocation must reach the barriers below.
  uint g = flat_workgroup_index();
  const bool group_valid = g < p.batch * p.tiles_m * p.tiles_n;
  if (!group_valid) g = 0;
  const uint tile_n = g % p.tiles_n;
  g /= p.tiles_n;
  const uint tile_m = g % p.tiles_m;
  const uint img = g / p.tiles_m;

  const uint hw = p.h * p.w;
  const uint hwo = p.ho * p.wo;
  const uint K = p.cin * KK;
  const uint co0 = tile_m * BM;
  const uint p0 = tile_n * BN;
  const uint x_base = img * p.cin * hw;

  // Top-left input tap of every pixel this invocation stages: fixed across K steps, so the
  // division by the output width happens once, here.
  int iy0[B_SLOTS][4], ix0[B_SLOTS][4];
  for (uint r = 0; r < B_SLOTS; ++r) {
    const uint n4 = (l + r * WG) % BN4;
    for (uint q = 0; q < 4; ++q) {
      const uint pix = p0 + n4 * 4 + q;
      const uint oy = pix / p.wo, ox = pix % p.wo;
      iy0[r][q] = pix < hwo ? int(oy * p.stride_y) - int(p.pad_y) : kFar;
      ix0[r][q] = int(ox * p.stride_x) - int(p.pad_x);
    }
  }

  const uint ty = (TY == 1) ? 0 : l / TX;
  const uint tx = (TY == 1) ? l : l % TX;

  vec4 acc[TM][TN4];
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN4; ++j) acc[i][j] = vec4(0.0);

  for (uint k0 = 0; k0 < K; k0 += BK) {
    for (uint r = 0; r < A_SLOTS; ++r) {
      const uint e = l + r * WG;
      const uint kk = e % BK, m4 = e / BK;
      const uint k = k0 + kk;
      vec4 v = vec4(0.0);
      for (uint q = 0; q < 4; ++q) {
        const uint co = co0 + m4 * 4 + q;
        const bool ok = co < p.cout && k < K;
        v[q] = wt[ok ? co * K + k : 0];
        if (!ok) v[q] = 0.0;
      }
      if (e < BK * BM4) sA[kk * AS4 + m4] = v;
    }
    for (uint r = 0; r < B_SLOTS; ++r) {
      const uint e = l + r * WG;
      const uint kk = e / BN4, n4 = e % BN4;
      const uint k = k0 + kk;
      const uint ci = k / KK, rem = k % KK;
      const int ky = int(rem / KW), kx = int(rem % KW);
      vec4 v;
      for (uint q = 0; q < 4; ++q) {
        const int iy = iy0[r][q] + ky, ix = ix0[r][q] + kx;
        const bool ok = k < K && uint(iy) < p.h && uint(ix) < p.w;
        v[q] = float(x[ok ? x_base + ci * hw + uint(iy) * p.w + uint(ix) : 0]);
        if (!ok) v[q] = 0.0;
      }
      if (e < BK * BN4) sB[kk * BN4 + n4] = v;
    }
    barrier();
    for (uint kk = 0; kk < BK; ++kk) {
      vec4 a[TM4], b[TN4];
      for (uint i = 0; i < TM4; ++i) a[i] = sA[kk * AS4 + i * TY + ty];
      for (uint j = 0; j < TN4; ++j) b[j] = sB[kk * BN4 + j * TX + tx];
      for (uint i = 0; i < TM; ++i)
        for (uint j = 0; j < TN4; ++j) acc[i][j] = fma(vec4(a[i / 4][i % 4]), b[j], acc[i][j]);
    }
    barrier();
  }

  if (!group_valid) return;  // after the last barrier
  const uint y_base = img * p.cout * hwo;
  for (uint i = 0; i < TM; ++i) {
    const uint co = co0 + ((i / 4) * TY + ty) * 4 + i % 4;
    if (co >= p.cout) continue;
    const float bv = p.has_bias != 0u ? bias[co] : 0.0;
    for (uint j = 0; j < TN4; ++j)
      for (uint q = 0; q < 4; ++q) {
        const uint pix = p0 + (j * TX + tx) * 4 + q;
        if (pix >= hwo) continue;
        float v = acc[i][j][q] + bv;
        if (p.relu != 0u) v = max(v, 0.0);
        y[y_base + co * hwo + pix] = OUT_T(v);
      }
  }
}
