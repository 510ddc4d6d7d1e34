#version 450
// The dense products of gemm.comp (same forms, epilogue, row sums and push constants; see there), laid out
// for CPU Vulkan drivers such as lavapipe, where a subgroup is one SIMD register of lanes and every
// storage or shared-memory access becomes a loop over the lanes with a bounds check per lane
// (two orders of magnitude dearer than an FMA), while moving a value between lanes is one
// register shuffle. So nothing goes through shared memory, A and B are read as uniform texel
// buffers (a texel fetch gathers the lanes' quads without that loop: 1.6-2.3x the kernel's speed
// on lavapipe against storage-buffer loads, bench gemmv_*), and every loaded value feeds as
// many FMAs as the register tile allows:
//   - each lane owns TM rows of the subgroup's tile of C and loads its own A values as vec4s;
//   - the TN columns of the tile are the same for all lanes: the lanes load B cooperatively, each
//     a different vec4, and hand the values to each other with subgroupBroadcast from constant
//     lanes (a shuffle, no memory access);
//   - the lane's TM x TN tile accumulates in registers (spilled to the stack on a CPU, which
//     still costs far less than a buffer access).
// One subgroup per tile, SUBGROUPS subgroups per work group, no barriers. The host picks this
// kernel only when A and B can be read as aligned quads (base, row stride and contiguous length
// multiples of 4; for NN and NT also K), and passes the device's subgroup size as SG. The texel
// views say whether a quad is fp32 or fp16 (RGBA32F or RGBA16F); the fetch widens to fp32 either
// way, so one variant serves every storage type.
//
// Rows of the tile: NN/NT: lane l owns rows m0 + i * SG + l (its A rows are k-contiguous, one
// vec4 holds four k); TN: A is [K,M], a vec4 holds four consecutive rows at one k, so lane l owns
// rows m0 + ((i / 4) * SG + l) * 4 + i % 4.
//! variant gemm_sg:
//! variant gemm_sg_c4: C_VEC4
#extension GL_GOOGLE_include_directive : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_ballot : require
#extension GL_EXT_control_flow_attributes : require
#include "common.glsl"

layout(constant_id = 3) const uint SG = 8;         // the device's subgroup size
layout(constant_id = 4) const uint TM = 4;         // rows per lane (a multiple of 4 for TN)
layout(constant_id = 5) const uint TN = 32;        // columns per tile, a multiple of 4 * SG
layout(constant_id = 6) const uint FORM = 0;       // 0 NN, 1 NT, 2 TN (host's GemmForm)
layout(constant_id = 7) const uint SUBGROUPS = 1;  // tiles per work group (local size SG * SUBGROUPS)
// 1: the lanes load B cooperatively and spread it with subgroupBroadcast; 0: every lane loads
// the same (subgroup-uniform) quads of B. On lavapipe both cost a lane loop per access, and
// the broadcasts one more each, so 0 won at large register tiles.
layout(constant_id = 8) const uint SHARE = 0;

const bool A_KM = FORM == 2u;  // A stored [K,M]
const bool B_NK = FORM == 1u;  // B stored [N,K]
const uint ROWS = SG * TM;     // rows of C per tile
const uint BR = B_NK ? TN / SG : TN / (4u * SG);  // B quads each lane loads per k (NT: per k quad)

layout(binding = 0) uniform samplerBuffer a4;  // quads of A, viewed from its first bound element
layout(binding = 1) uniform samplerBuffer b4;
#define A4(i) texelFetch(a4, int(i))
#define B4(i) texelFetch(b4, int(i))
layout(std430, binding = 2) readonly buffer Bias { float bias[]; };
#ifdef C_VEC4
// Chosen by the host when C's base, row stride and N are multiples of 4: the epilogue then
// writes (and with accumulate, reads) C a quad at a time.
layout(std430, binding = 3) buffer C { vec4 c4[]; };
#else
layout(std430, binding = 3) buffer C { float c[]; };
#endif
#include "push_constants/gemm.h"

// subgroupBroadcast needs a constant lane before SPIR-V 1.5, so the lanes are spelled out; the
// ones at or past SG fold away with the specialization constant.
#define FOR_LANES(X) \
  X(0u) X(1u) X(2u) X(3u) X(4u) X(5u) X(6u) X(7u) X(8u) X(9u) X(10u) X(11u) X(12u) X(13u) X(14u) X(15u) \
  X(16u) X(17u) X(18u) X(19u) X(20u) X(21u) X(22u) X(23u) X(24u) X(25u) X(26u) X(27u) X(28u) X(29u) X(30u) X(31u) \
  X(32u) X(33u) X(34u) X(35u) X(36u) X(37u) X(38u) X(39u) X(40u) X(41u) X(42u) X(43u) X(44u) X(45u) X(46u) X(47u) \
  X(48u) X(49u) X(50u) X(51u) X(52u) X(53u) X(54u) X(55u) X(56u) X(57u) X(58u) X(59u) X(60u) X(61u) X(62u) X(63u)

uint row_of(uint m0, uint i, uint l) {
  return A_KM ? m0 + ((i / 4u) * SG + l) * 4u + i % 4u : m0 + i * SG + l;
}

void main() {
  const uint l = gl_SubgroupInvocationID;
  const uint g = flat_workgroup_index() * SUBGROUPS + gl_SubgroupID;
  if (g >= p.tiles_m * p.tiles_n) return;  // no barriers: finished subgroups may leave
  const uint m0 = (g / p.tiles_n) * ROWS;
  const uint n0 = (g % p.tiles_n) * TN;

  float acc[TM][TN];
  [[unroll]] for (uint i = 0; i < TM; ++i)
    [[unroll]] for (uint j = 0; j < TN; ++j) acc[i][j] = 0.0;
  // The row sums, by the tiles of the first column block (subgroup-uniform), in order of k as in
  // gemm.comp.
  const bool sums_here = p.row_sums != 0u && n0 == 0u;
  float rs[TM];
  [[unroll]] for (uint i = 0; i < TM; ++i) rs[i] = 0.0;

  // Quad indices of the loads that do not depend on k, clamped into the matrix (tails compute
  // on duplicated rows and columns and are not stored).
  uint a_base[A_KM ? TM / 4u : TM];
  [[unroll]] for (uint i = 0; i < (A_KM ? TM / 4u : TM); ++i) {
    const uint m = min(A_KM ? m0 + (i * SG + l) * 4u : m0 + i * SG + l, A_KM ? p.m - 4u : p.m - 1u);
    a_base[i] = A_KM ? p.a_first + m : p.a_first + m * p.lda;
  }
  uint b_base[BR];
  [[unroll]] for (uint r = 0; r < BR; ++r) {
    const uint n = min(B_NK ? n0 + r * SG + l : n0 + (r * SG + l) * 4u, B_NK ? p.n - 1u : p.n - 4u);
    b_base[r] = B_NK ? p.b_first + n * p.ldb : p.b_first + n;
  }

  for (uint k0 = 0; k0 < p.k; k0 += 4u) {
    float av[TM][4];  // [row][k within the quad]
    float bv[4][TN];  // [k within the quad][column], the same in every lane
    if (!A_KM) {
      [[unroll]] for (uint i = 0; i < TM; ++i) {
        const vec4 v = A4((a_base[i] + k0) / 4u);
        [[unroll]] for (uint q = 0; q < 4; ++q) av[i][q] = v[q];
      }
    } else {
      [[unroll]] for (uint q = 0; q < 4; ++q) {
        const bool kin = k0 + q < p.k;
        const uint k = min(k0 + q, p.k - 1u);
        [[unroll]] for (uint i = 0; i < TM / 4u; ++i) {
          const vec4 v = kin ? A4((a_base[i] + k * p.lda) / 4u) : vec4(0.0);
          [[unroll]] for (uint t = 0; t < 4; ++t) av[i * 4u + t][q] = v[t];
        }
      }
    }
    if (SHARE == 0u && B_NK) {
      [[unroll]] for (uint j = 0; j < TN; ++j) {
        const uint n = min(n0 + j, p.n - 1u);
        const vec4 v = B4((p.b_first + n * p.ldb + k0) / 4u);
        [[unroll]] for (uint q = 0; q < 4; ++q) bv[q][j] = v[q];
      }
    } else if (SHARE == 0u) {
      [[unroll]] for (uint q = 0; q < 4; ++q) {
        const uint k = min(k0 + q, p.k - 1u);
        [[unroll]] for (uint j = 0; j < TN; j += 4u) {
          const uint n = min(n0 + j, p.n - 4u);
          const vec4 v = B4((p.b_first + k * p.ldb + n) / 4u);
          [[unroll]] for (uint t = 0; t < 4; ++t) bv[q][j + t] = v[t];
        }
      }
    } else if (B_NK) {
      [[unroll]] for (uint r = 0; r < BR; ++r) {
        const vec4 v = B4((b_base[r] + k0) / 4u);
#define NT_LANE(S) \
  if ((S) < SG)     \
    [[unroll]] for (uint q = 0; q < 4; ++q) bv[q][r * SG + (S)] = subgroupBroadcast(v[q], (S));
        FOR_LANES(NT_LANE)
      }
    } else {
      [[unroll]] for (uint q = 0; q < 4; ++q) {
        const uint k = min(k0 + q, p.k - 1u);  // NN has K % 4 == 0; TN's tail has A zeroed
        [[unroll]] for (uint r = 0; r < BR; ++r) {
          const vec4 v = B4((b_base[r] + k * p.ldb) / 4u);
#define KN_LANE(S) \
  if ((S) < SG)     \
    [[unroll]] for (uint t = 0; t < 4; ++t) bv[q][(r * SG + (S)) * 4u + t] = subgroupBroadcast(v[t], (S));
          FOR_LANES(KN_LANE)
        }
      }
    }
    if (sums_here)
      [[unroll]] for (uint i = 0; i < TM; ++i) rs[i] = (((rs[i] + av[i][0]) + av[i][1]) + av[i][2]) + av[i][3];
    // k innermost: each accumulator is read and written once per quad of k, not once per k (on a
    // CPU the tile lives in stack memory, and that traffic bounded the loop: 1.3-1.6x on lavapipe).
    // Two quads per step measured no faster again.
    [[unroll]] for (uint i = 0; i < TM; ++i)
      [[unroll]] for (uint j = 0; j < TN; ++j)
        [[unroll]] for (uint q = 0; q < 4; ++q) acc[i][j] = fma(av[i][q], bv[q][j], acc[i][j]);
  }

  [[unroll]] for (uint i = 0; i < TM; ++i) {
    // Stores are guarded by ifs, not left with break or continue, so that every loop over the
    // tile unrolls: one indirectly indexed access would put the whole tile in scratch memory,
    // which on a CPU driver costs as much as a buffer access.
    const uint m = row_of(m0, i, l);
    const uint row = p.c_first + m * p.ldc;
    if (sums_here && m < p.m) {
      float s = rs[i];
#ifdef C_VEC4
      if (p.accumulate != 0u) s += c4[(p.sums_first + m) / 4u][(p.sums_first + m) % 4u];
      c4[(p.sums_first + m) / 4u][(p.sums_first + m) % 4u] = s;
#else
      if (p.accumulate != 0u) s += c[p.sums_first + m];
      c[p.sums_first + m] = s;
#endif
    }
#ifdef C_VEC4
    [[unroll]] for (uint j = 0; j < TN; j += 4u) {
      const uint n = n0 + j;
      if (m < p.m && n < p.n) {
        vec4 v = vec4(acc[i][j], acc[i][j + 1u], acc[i][j + 2u], acc[i][j + 3u]);
        if (p.has_bias != 0u)
          v += vec4(bias[p.bias_first + n], bias[p.bias_first + n + 1u], bias[p.bias_first + n + 2u],
                    bias[p.bias_first + n + 3u]);
        if (p.relu != 0u) v = max(v, vec4(0.0));
        const uint idx = (row + n) / 4u;
        if (p.accumulate != 0u) v += c4[idx];
        c4[idx] = v;
      }
    }
#else
    [[unroll]] for (uint j = 0; j < TN; ++j) {
      const uint n = n0 + j;
      if (m < p.m && n < p.n) {
        float v = acc[i][j];
        if (p.has_bias != 0u) v += bias[p.bias_first + n];
        if (p.relu != 0u) v = max(v, 0.0);
        const uint idx = row + n;
        if (p.accumulate != 0u) v += c[idx];
        c[idx] = v;
      }
    }
#endif
  }
}
