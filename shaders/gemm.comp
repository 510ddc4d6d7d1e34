#version 450
// C[M,N] (+)= epilogue(op(A) op(B)), the dense layers of the ACE head in its three forms:
//   NN: A[M,K]   B[K,N]    (backward data, dX = dY W)
//   NT: A[M,K]   B[N,K]^T  (forward, Y = X W^T, as PyTorch's Linear)
//   TN: A[K,M]^T B[K,N]    (weight gradient, dW = dY^T X)
// epilogue(v) = relu?(v + bias[n]); with `accumulate` the result is added to C (gradient
// accumulation). Row-major views with row strides lda, ldb, ldc in elements. With `row_sums` the
// kernel also writes s[m] = sum_k op(A)[m,k] (added to s with `accumulate`): for a weight
// gradient that is the bias gradient, sum over the batch of dY, which then costs no pass of its
// own. They are written through C's binding (from element sums_first), so that the kernel stays
// within the 4 storage buffers every Vulkan device offers.
//
// Same structure as conv2d_gemm.comp: each K step stages a BK x BM slice of op(A) and a BK x BN
// slice of op(B) in shared memory, stored [k][quad of m or n] so the inner loop reads vec4s, and
// every invocation accumulates a TM x TN register micro-tile in fp32. The form is a
// specialization constant, so each pipeline only carries the index arithmetic of its own form;
// staging walks the contiguous dimension of each operand across neighbouring invocations.
//
// A and B are fp32 or fp16 storage (widened on load); C and bias are fp32.
//! variant gemm_f32_f32:
//! variant gemm_f16_f32: A_FP16
//! variant gemm_f32_f16: B_FP16
//! variant gemm_f16_f16: A_FP16 B_FP16
#extension GL_GOOGLE_include_directive : require
#include "common.glsl"
#include "storage.glsl"

#ifdef A_FP16
#define A_T float16_t
#else
#define A_T float
#endif
#ifdef B_FP16
#define B_T float16_t
#else
#define B_T float
#endif

layout(constant_id = 3) const uint BM = 64;  // rows of C per work group
layout(constant_id = 4) const uint BN = 64;  // columns of C per work group
layout(constant_id = 5) const uint BK = 16;  // reduction slice per shared-memory step
layout(constant_id = 6) const uint TM = 8;   // micro-tile rows per invocation, a multiple of 4
layout(constant_id = 7) const uint TN = 8;   // micro-tile columns per invocation, a multiple of 4
layout(constant_id = 8) const uint FORM = 0; // 0 NN, 1 NT, 2 TN (host's GemmForm)
// 1: A is staged with vec4 loads, 2: B is; the host sets them when the view's base, row stride
// and contiguous length are multiples of 4, so a quad never straddles a row end.
layout(constant_id = 9) const uint VEC = 0;

// The host sets local_size_x = (BM / TM) * (BN / TN), y = z = 1, and checks the divisibility
// (BK too is a multiple of 4).
const uint TX = BN / TN;
const uint TY = BM / TM;
const uint WG = TX * TY;
const uint BM4 = BM / 4, BN4 = BN / 4, TM4 = TM / 4, TN4 = TN / 4;
// One vec4 of padding per A-tile row, as in conv2d_gemm.comp: k-fastest stores would otherwise
// land a warp's stores in one bank on GPUs.
const uint AS4 = BM4 + 1;
const uint A_SLOTS = (BK * BM4 + WG - 1) / WG;
const uint B_SLOTS = (BK * BN4 + WG - 1) / WG;
const bool A_K_CONTIGUOUS = FORM != 2u;  // A[M,K] (NN, NT) rather than A[K,M] (TN)
const bool B_K_CONTIGUOUS = FORM == 1u;  // B[N,K] (NT) rather than B[K,N] (NN, TN)
const bool A_VEC = (VEC & 1u) != 0u, B_VEC = (VEC & 2u) != 0u;
// lavapipe runs each shared or storage access as a loop over the SIMD lanes, so staging with one
// vec4 load and one vec4 store per quad costs a quarter of four scalar loads. A quad of a
// K-contiguous operand runs along k, so those tiles are then stored [row][k / 4] instead; the
// inner loop reads as many vec4s either way.
const bool A_KQ = A_VEC && A_K_CONTIGUOUS;
const bool B_KQ = B_VEC && B_K_CONTIGUOUS;
const uint BK4 = BK / 4;
const uint KS4 = BK4 + 1;  // row pitch of a [row][k / 4] tile, padded like AS4

#ifdef A_FP16
#define A4_T f16vec4
#else
#define A4_T vec4
#endif
#ifdef B_FP16
#define B4_T f16vec4
#else
#define B4_T vec4
#endif
// One declaration per binding (the host checks the count): element i is a4[i >> 2][i & 3].
layout(std430, binding = 0) readonly buffer A { A4_T a4[]; };
layout(std430, binding = 1) readonly buffer B { B4_T b4[]; };
layout(std430, binding = 2) readonly buffer Bias { float bias[]; };
layout(std430, binding = 3) buffer C { float c[]; };
#include "push_constants/gemm.h"

shared vec4 sA[A_KQ ? BM * KS4 : BK * AS4];  // [kk][m / 4], or [m][kk / 4] when A_KQ
shared vec4 sB[B_KQ ? BN * KS4 : BK * BN4];  // [kk][n / 4], or [n][kk / 4] when B_KQ

void main() {
  const uint l = gl_LocalInvocationID.x;
  // A folded dispatch may carry a few groups past the end: they run masked instead of returning,
  // because every invocation must reach the barriers.
  uint g = flat_workgroup_index();
  const bool group_valid = g < p.tiles_m * p.tiles_n;
  if (!group_valid) g = 0;
  const uint tile_n = g % p.tiles_n;
  const uint tile_m = g / p.tiles_n;
  const uint m0 = tile_m * BM;
  const uint n0 = tile_n * BN;

  const uint ty = (TY == 1) ? 0 : l / TX;
  const uint tx = (TY == 1) ? l : l % TX;

  vec4 acc[TM][TN4];
  for (uint i = 0; i < TM; ++i)
    for (uint j = 0; j < TN4; ++j) acc[i][j] = vec4(0.0);
  // The row sums: each row once, by the first column of invocations of the first column tile,
  // in order of k like the products (every kernel and staging path gives the same bits).
  const bool sums_here = p.row_sums != 0u && tile_n == 0u && tx == 0u;
  float rs[TM];
  for (uint i = 0; i < TM; ++i) rs[i] = 0.0;

  for (uint k0 = 0; k0 < p.k; k0 += BK) {
    if (A_KQ) {
      for (uint r = 0; r < (BM * BK4 + WG - 1) / WG; ++r) {
        const uint e = l + r * WG;
        const uint k4 = e % BK4, mm = e / BK4;
        const uint m = m0 + mm, k = k0 + k4 * 4;
        const bool ok = m < p.m && k < p.k;
        const vec4 v = vec4(a4[ok ? (p.a_first + m * p.lda + k) / 4 : 0]);
        if (e < BM * BK4) sA[mm * KS4 + k4] = ok ? v : vec4(0.0);
      }
    } else if (A_VEC) {  // A[K,M]: quads along m
      for (uint r = 0; r < A_SLOTS; ++r) {
        const uint e = l + r * WG;
        const uint kk = e / BM4, m4 = e % BM4;
        const uint m = m0 + m4 * 4, k = k0 + kk;
        const bool ok = m < p.m && k < p.k;
        const vec4 v = vec4(a4[ok ? (p.a_first + k * p.lda + m) / 4 : 0]);
        if (e < BK * BM4) sA[kk * AS4 + m4] = ok ? v : vec4(0.0);
      }
    } else {
      for (uint r = 0; r < A_SLOTS; ++r) {
        const uint e = l + r * WG;
        const uint kk = A_K_CONTIGUOUS ? e % BK : e / BM4;
        const uint m4 = A_K_CONTIGUOUS ? e / BK : e % BM4;
        const uint k = k0 + kk;
        vec4 v;
        for (uint q = 0; q < 4; ++q) {
          const uint m = m0 + m4 * 4 + q;
          const bool ok = m < p.m && k < p.k;
          const uint idx = A_K_CONTIGUOUS ? m * p.lda + k : k * p.lda + m;
          const uint ai = ok ? p.a_first + idx : 0;
          v[q] = float(a4[ai >> 2][ai & 3u]);
          if (!ok) v[q] = 0.0;
        }
        if (e < BK * BM4) sA[kk * AS4 + m4] = v;
      }
    }
    if (B_KQ) {
      for (uint r = 0; r < (BN * BK4 + WG - 1) / WG; ++r) {
        const uint e = l + r * WG;
        const uint k4 = e % BK4, nn = e / BK4;
        const uint n = n0 + nn, k = k0 + k4 * 4;
        const bool ok = n < p.n && k < p.k;
        const vec4 v = vec4(b4[ok ? (p.b_first + n * p.ldb + k) / 4 : 0]);
        if (e < BN * BK4) sB[nn * KS4 + k4] = ok ? v : vec4(0.0);
      }
    } else if (B_VEC) {  // B[K,N]: quads along n
      for (uint r = 0; r < B_SLOTS; ++r) {
        const uint e = l + r * WG;
        const uint kk = e / BN4, n4 = e % BN4;
        const uint n = n0 + n4 * 4, k = k0 + kk;
        const bool ok = n < p.n && k < p.k;
        const vec4 v = vec4(b4[ok ? (p.b_first + k * p.ldb + n) / 4 : 0]);
        if (e < BK * BN4) sB[kk * BN4 + n4] = ok ? v : vec4(0.0);
      }
    } else {
      for (uint r = 0; r < B_SLOTS; ++r) {
        const uint e = l + r * WG;
        const uint kk = B_K_CONTIGUOUS ? e % BK : e / BN4;
        const uint n4 = B_K_CONTIGUOUS ? e / BK : e % BN4;
        const uint k = k0 + kk;
        vec4 v;
        for (uint q = 0; q < 4; ++q) {
          const uint n = n0 + n4 * 4 + q;
          const bool ok = n < p.n && k < p.k;
          const uint idx = B_K_CONTIGUOUS ? n * p.ldb + k : k * p.ldb + n;
          const uint bi = ok ? p.b_first + idx : 0;
          v[q] = float(b4[bi >> 2][bi & 3u]);
          if (!ok) v[q] = 0.0;
        }
        if (e < BK * BN4) sB[kk * BN4 + n4] = v;
      }
    }
    barrier();
    if (!A_KQ && !B_KQ) {
      for (uint kk = 0; kk < BK; ++kk) {
        vec4 av[TM4], bv[TN4];
        for (uint i = 0; i < TM4; ++i) av[i] = sA[kk * AS4 + i * TY + ty];
        for (uint j = 0; j < TN4; ++j) bv[j] = sB[kk * BN4 + j * TX + tx];
        if (sums_here)
          for (uint i = 0; i < TM; ++i) rs[i] += av[i / 4][i % 4];
        for (uint i = 0; i < TM; ++i)
          for (uint j = 0; j < TN4; ++j) acc[i][j] = fma(vec4(av[i / 4][i % 4]), bv[j], acc[i][j]);
      }
    } else for (uint k4 = 0; k4 < BK4; ++k4) {
      float af[4][TM], bf[4][TN];  // [k within the quad][row or column of the micro-tile]
      for (uint i = 0; i < TM; ++i) {
        if (A_KQ) {
          const vec4 v = sA[(((i / 4) * TY + ty) * 4 + i % 4) * KS4 + k4];
          for (uint q = 0; q < 4; ++q) af[q][i] = v[q];
        } else if (i % 4 == 0) {
          for (uint q = 0; q < 4; ++q) {
            const vec4 v = sA[(k4 * 4 + q) * AS4 + (i / 4) * TY + ty];
            for (uint t = 0; t < 4; ++t) af[q][i + t] = v[t];
          }
        }
      }
      for (uint j = 0; j < TN; ++j) {
        if (B_KQ) {
          const vec4 v = sB[(((j / 4) * TX + tx) * 4 + j % 4) * KS4 + k4];
          for (uint q = 0; q < 4; ++q) bf[q][j] = v[q];
        } else if (j % 4 == 0) {
          for (uint q = 0; q < 4; ++q) {
            const vec4 v = sB[(k4 * 4 + q) * BN4 + (j / 4) * TX + tx];
            for (uint t = 0; t < 4; ++t) bf[q][j + t] = v[t];
          }
        }
      }
      if (sums_here)
        for (uint i = 0; i < TM; ++i) rs[i] = (((rs[i] + af[0][i]) + af[1][i]) + af[2][i]) + af[3][i];
      for (uint q = 0; q < 4; ++q)
        for (uint i = 0; i < TM; ++i)
          for (uint j = 0; j < TN4; ++j)
            acc[i][j] = fma(vec4(af[q][i]), vec4(bf[q][j * 4], bf[q][j * 4 + 1], bf[q][j * 4 + 2], bf[q][j * 4 + 3]),
                            acc[i][j]);
    }
    barrier();
  }

  if (!group_valid) return;  // after the last barrier
  for (uint i = 0; i < TM; ++i) {
    const uint m = m0 + ((i / 4) * TY + ty) * 4 + i % 4;
    if (m >= p.m) continue;
    if (sums_here) {
      float s = rs[i];
      if (p.accumulate != 0u) s += c[p.sums_first + m];
      c[p.sums_first + m] = s;
    }
    for (uint j = 0; j < TN4; ++j)
      for (uint q = 0; q < 4; ++q) {
        const uint n = n0 + (j * TX + tx) * 4 + q;
        if (n >= p.n) continue;
        float v = acc[i][j][q];
        if (p.has_bias != 0u) v += bias[p.bias_first + n];
        if (p.relu != 0u) v = max(v, 0.0);
        const uint idx = p.c_first + m * p.ldc + n;
        if (p.accumulate != 0u) v += c[idx];
        c[idx] = v;
      }
  }
}
