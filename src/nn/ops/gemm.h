#pragma once
// Dense matrix products for the ACE head's training, in the three forms a linear layer needs:
//   NN: C[M,N] = A[M,K]   B[K,N]     (backward data: dX = dY W)
//   NT: C[M,N] = A[M,K]   B[N,K]^T   (forward: Y = X W^T, PyTorch's Linear)
//   TN: C[M,N] = A[K,M]^T B[K,N]     (weight gradient: dW = dY^T X)
// Row-major views with row strides in elements. A and B are fp32 or fp16 storage each (fp32
// arithmetic and accumulation); C and the bias are fp32. Fused epilogue:
//   C = (accumulate ? C : 0) + relu?(op(A) op(B) + bias[n])
// and, on request, the row sums of op(A), s[m] = (accumulate ? s[m] : 0) + sum_k op(A)[m,k]: for a
// weight gradient dW = dY^T X they are the bias gradient, summed while dY is read anyway.
#include <algorithm>
#include <cstdint>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::nn {

enum class GemmForm { NN, NT, TN };

struct GemmArgs {
  GemmForm form = GemmForm::NN;
  uint32_t m = 0, n = 0, k = 0;
  // Row strides in elements; 0 means packed (the row length of the stored matrix: K for A in NN
  // and NT, M for A in TN; N for B in NN and TN, K for B in NT; N for C).
  uint32_t lda = 0, ldb = 0, ldc = 0;
  DType a_dtype = DType::F32, b_dtype = DType::F32;

  gpu::BufferRange a, b;  // values of a_dtype / b_dtype; offsets a multiple of the element size
  gpu::BufferRange c;     // fp32; read as well when accumulate is set
  gpu::BufferRange bias;  // n floats added to every row; buffer == nullptr means no bias
  // m floats (fp32) written with the row sums of op(A); buffer == nullptr means none. In C's
  // buffer, outside C's view: the kernels write them through C's binding (4 storage buffers, the
  // Vulkan minimum), e.g. a layer's bias gradient right after its weight gradient.
  gpu::BufferRange row_sums;
  bool relu = false;
  bool accumulate = false;

  uint64_t flops() const { return 2ull * m * n * k; }
};

// Which shader computes the product.
//   SharedTiles (shaders/gemm.comp): work groups stage tiles of A and B in shared memory; the
//     kernel for GPUs, and for any shape or alignment.
//   Subgroup (shaders/gemm_subgroup.comp): no shared memory, each subgroup fetches its operands
//     as quads from texel views of A and B (fp32 or fp16) and keeps its tile in registers; for
//     CPU drivers (lavapipe), where every storage-buffer access is a loop over the SIMD lanes.
//     Needs the ballot subgroup operations, quad-aligned A and B, and views of them within
//     maxTexelBufferElements (gemm_subgroup_applies()).
enum class GemmKernel { SharedTiles, Subgroup };

// How one dispatch is tiled (the shader's specialization constants).
// SharedTiles: a work group computes a block_m x block_n tile of C, stepping block_k along K;
// each of its (block_m / tile_m) * (block_n / tile_n) invocations owns a tile_m x tile_n
// micro-tile. tile_m, tile_n and block_k are multiples of 4 (the shader reads shared memory as
// vec4).
// Subgroup: each subgroup computes a (subgroup size * tile_m) x tile_n tile of C, every lane
// tile_m of its rows (a multiple of 4 for TN) and all tile_n columns (a multiple of 4 * subgroup
// size); a work group holds `subgroups` subgroups. block_* are unused.
struct GemmTiling {
  uint32_t block_m = 64, block_n = 64, block_k = 16;
  uint32_t tile_m = 16, tile_n = 16;
  GemmKernel kernel = GemmKernel::SharedTiles;
  uint32_t subgroups = 1;
  // Subgroup: B loaded once per subgroup, a different quad per lane, and spread by broadcasts,
  // instead of every lane loading the same quads (on lavapipe the latter won at 16 x 32).
  bool share_b = false;

  uint32_t invocations() const { return (block_m / tile_m) * (block_n / tile_n); }
  // Either shared layout of each tile (the shader picks one by alignment), so the larger.
  uint32_t shared_bytes() const {
    const uint32_t a = std::max(block_k * (block_m / 4 + 1), block_m * (block_k / 4 + 1));
    const uint32_t b = std::max(block_k * (block_n / 4), block_n * (block_k / 4 + 1));
    return 16 * (a + b);
  }
};

// Whether the Subgroup kernel can compute this product on this device.
bool gemm_subgroup_applies(const gpu::Context& ctx, const GemmArgs& args);

// The tiling gemm() picks for this shape on this device (within 128 invocations and 16 KiB of
// shared memory, docs/portability.md).
GemmTiling gemm_default_tiling(const gpu::Context& ctx, const GemmArgs& args);

// Records the product on `s`. Throws Error(InvalidArgument) for an empty shape, a stride below the
// row length, a range too small for the view, C or the row sums overlapping an input or each other,
// row sums outside C's buffer, or a view too large for
// 32-bit indexing; Error(Unsupported) for fp16 on a device without 16-bit storage or a tiling the
// device cannot run. `tiling` overrides the default (tests and tuning).
void gemm(gpu::Stream& s, const GemmArgs& args, const GemmTiling* tiling = nullptr);

}  // namespace focustune::nn
