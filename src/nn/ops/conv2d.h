#pragma once
// 2D convolution (cross-correlation, as in PyTorch and ONNX) for the backbones' layers.
// Activations NCHW, fp32 or fp16 storage (input and output alike, fp32 arithmetic); weights
// [Cout][Cin][KH][KW] and bias [Cout] always fp32. Zero padding, optional fused ReLU.
#include <cstdint>
#include <string>

#include "gpu/stream.h"
#include "nn/dtype.h"

namespace focustune::nn {

struct Conv2dArgs {
  uint32_t batch = 1;
  uint32_t in_channels = 0, height = 0, width = 0;  // input [batch][in_channels][height][width]
  uint32_t out_channels = 0;
  uint32_t kernel_h = 3, kernel_w = 3;
  uint32_t stride_h = 1, stride_w = 1;
  uint32_t pad_h = 1, pad_w = 1;  // zeros on both sides
  bool relu = false;
  DType dtype = DType::F32;  // of input and output

  gpu::BufferRange input;    // batch * in_channels * height * width values of `dtype`
  gpu::BufferRange weights;  // out_channels * in_channels * kernel_h * kernel_w floats
  gpu::BufferRange bias;     // out_channels floats; buffer == nullptr means no bias
  gpu::BufferRange output;   // batch * out_channels * out_height() * out_width() values of `dtype`

  // floor((size + 2 pad - kernel) / stride) + 1; 0 when the kernel does not fit.
  uint32_t out_height() const;
  uint32_t out_width() const;
  uint64_t flops() const;  // 2 * multiply-adds
};

// Which kernel runs a convolution and how it is tiled (the shaders' specialization constants).
// - Gemm (shaders/conv2d_gemm.comp, an implicit GEMM): a work group computes block_m output
//   channels x block_n output pixels, stepping block_k along Cin*KH*KW; each of its
//   (block_m / tile_m) * (block_n / tile_n) invocations owns a tile_m x tile_n micro-tile.
//   tile_m and tile_n are multiples of 4 (the shader reads shared memory as vec4).
// - Direct (shaders/conv2d_direct.comp, no shared memory): each of direct_invocations invocations
//   owns direct_channels output channels x direct_pixels output pixels in registers.
enum class Conv2dKernel { Gemm, Direct };

struct Conv2dTiling {
  uint32_t block_m = 64, block_n = 64, block_k = 16;
  uint32_t tile_m = 8, tile_n = 8;
  Conv2dKernel kernel = Conv2dKernel::Gemm;
  uint32_t direct_channels = 8, direct_pixels = 4, direct_invocations = 64;

  uint32_t invocations() const {
    return kernel == Conv2dKernel::Direct ? direct_invocations : (block_m / tile_m) * (block_n / tile_n);
  }
  uint32_t shared_bytes() const {
    return kernel == Conv2dKernel::Direct ? 0 : 16 * block_k * (block_m / 4 + 1 + block_n / 4);
  }
};

// The tiling conv2d() picks for this shape on this device.
Conv2dTiling conv2d_default_tiling(const gpu::Context& ctx, const Conv2dArgs& args);

// The shader variant conv2d() runs for this shape on this device (self-check and benchmark labels).
std::string conv2d_kernel_name(const gpu::Context& ctx, const Conv2dArgs& args);

// Records the convolution on `s`. Throws Error(InvalidArgument) when the shape is empty or does
// not match the buffer ranges, when input and output overlap, or when a tensor is too large for
// 32-bit indexing; Error(Unsupported) for fp16 on a device without 16-bit storage or a tiling the
// device cannot run. `tiling` overrides the default (tests and tuning).
void conv2d(gpu::Stream& s, const Conv2dArgs& args, const Conv2dTiling* tiling = nullptr);

}  // namespace focustune::nn
