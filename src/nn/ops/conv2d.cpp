#include "nn/ops/conv2d.h"

#include <algorithm>
#include <string>

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "push_constants/conv2d_direct.h"
#include "push_constants/conv2d_gemm.h"

namespace focustune::nn {

namespace {

uint32_t out_size(uint32_t in, uint32_t kernel, uint32_t stride, uint32_t pad) {
  const uint64_t padded = uint64_t(in) + 2ull * pad;
  if (stride == 0 || kernel == 0 || padded < kernel) return 0;
  return static_cast<uint32_t>((padded - kernel) / stride + 1);
}

[[noreturn]] void bad(const std::string& what) { fail(ErrorCode::InvalidArgument, "conv2d: " + what); }

bool overlap(const gpu::BufferRange& a, const gpu::BufferRange& b) {
  return a.buffer == b.buffer && a.offset < b.offset + b.size && b.offset < a.offset + a.size;
}

void check_tiling(const gpu::Context& ctx, const Conv2dTiling& t) {
  const auto& info = ctx.info();
  if (t.kernel == Conv2dKernel::Direct) {
    if (t.direct_channels == 0 || t.direct_pixels == 0 || t.direct_invocations == 0)
      fail(ErrorCode::InvalidArgument, "conv2d: direct tiling needs at least one channel, pixel and invocation");
  } else if (t.block_k == 0 || t.tile_m == 0 || t.tile_n == 0 || t.tile_m % 4 != 0 || t.tile_n % 4 != 0 ||
             t.block_m == 0 || t.block_n == 0 || t.block_m % t.tile_m != 0 || t.block_n % t.tile_n != 0) {
    fail(ErrorCode::InvalidArgument,
         "conv2d: tiling needs micro-tiles in multiples of 4 and blocks in multiples of the micro-tile");
  }
  if (t.invocations() > info.max_workgroup_invocations || t.invocations() > info.max_workgroup_size[0] ||
      t.shared_bytes() > info.max_shared_memory)
    fail(ErrorCode::Unsupported, "conv2d: tiling of " + std::to_string(t.invocations()) + " invocations and " +
                                     std::to_string(t.shared_bytes()) + " bytes of shared memory exceeds " +
                                     info.name + "'s limits");
}

// Multiply-adds of the convolution, 2 FLOPs each; the bytes are the bound ranges' (each operand
// read once: the ideal the tiles approach).
gpu::Work conv_work(const Conv2dArgs& a) {
  return {2.0 * a.batch * a.out_channels * a.out_height() * a.out_width() * a.in_channels * a.kernel_h * a.kernel_w};
}

void record_gemm(gpu::Stream& s, const Conv2dArgs& a, const Conv2dTiling& t, const gpu::BufferRange& input,
                 const gpu::BufferRange& weights, const gpu::BufferRange& bias, const gpu::BufferRange& output,
                 bool has_bias) {
  using Push = push_constants::Conv2dGemmPush;
  gpu::Context& ctx = s.context();
  const uint32_t ho = a.out_height(), wo = a.out_width();
  const uint32_t tiles_m = static_cast<uint32_t>(ceil_div(a.out_channels, t.block_m));
  const uint32_t tiles_n = static_cast<uint32_t>(ceil_div(uint64_t(ho) * wo, t.block_n));
  const Push push{a.batch,    a.in_channels, a.height, a.width,        a.out_channels,  ho,      wo,     a.stride_h,
                  a.stride_w, a.pad_h,       a.pad_w,  a.relu ? 1u : 0u, has_bias ? 1u : 0u, tiles_m, tiles_n};
  const gpu::PipelineDesc desc{std::string("conv2d_gemm_") + dtype_suffix(a.dtype),
                               {t.invocations(), 1, 1},
                               {t.block_m, t.block_n, t.block_k, t.tile_m, t.tile_n, a.kernel_h, a.kernel_w},
                               t.shared_bytes(),
                               4,
                               sizeof(Push)};
  const gpu::Pipeline& p = ctx.pipeline(desc);
  s.dispatch(p, {gpu::in(input), gpu::in(weights), gpu::in(bias), gpu::out(output)}, push,
             gpu::fold_groups(uint64_t(a.batch) * tiles_m * tiles_n, ctx), conv_work(a));
}

// The direct kernel reads the weights a quad of k per texel where each output channel's row of
// k = Cin * KH * KW starts at a whole quad (every XFeat and ACE layer but the 1-channel stems):
// a quarter of the weight fetches, which on lavapipe cost more than the multiply-adds they feed.
bool direct_weight_quads(const Conv2dArgs& a) { return uint64_t(a.in_channels) * a.kernel_h * a.kernel_w % 4 == 0; }

void record_direct(gpu::Stream& s, const Conv2dArgs& a, const Conv2dTiling& t, const gpu::BufferRange& input,
                   const gpu::BufferRange& weights, const gpu::BufferRange& bias, const gpu::BufferRange& output,
                   bool has_bias) {
  using Push = push_constants::Conv2dDirectPush;
  gpu::Context& ctx = s.context();
  const uint32_t ho = a.out_height(), wo = a.out_width();
  const uint32_t tiles_m = static_cast<uint32_t>(ceil_div(a.out_channels, t.direct_channels));
  const uint32_t tiles_n =
      static_cast<uint32_t>(ceil_div(uint64_t(ho) * wo, uint64_t(t.direct_pixels) * t.direct_invocations));
  const Push push{a.batch,    a.in_channels, a.height,  a.width,          a.out_channels,     ho,      wo,
                  a.kernel_h, a.kernel_w,    a.stride_h, a.stride_w,      a.pad_h,            a.pad_w,
                  a.relu ? 1u : 0u, has_bias ? 1u : 0u, tiles_m, tiles_n};
  const bool weight_quads = direct_weight_quads(a);
  const gpu::PipelineDesc desc{std::string("conv2d_direct_") + dtype_suffix(a.dtype),
                               {t.direct_invocations, 1, 1},
                               {t.direct_channels, t.direct_pixels, weight_quads ? 4u : 1u},
                               0,
                               4,
                               sizeof(Push)};
  const gpu::Pipeline& p = ctx.pipeline(desc);
  s.dispatch(p,
             {gpu::in_texels(input, texel_format(a.dtype, false)),
              gpu::in_texels(weights, texel_format(DType::F32, weight_quads)), gpu::in(bias), gpu::out(output)},
             push, gpu::fold_groups(uint64_t(a.batch) * tiles_m * tiles_n, ctx), conv_work(a));
}

}  // namespace

uint32_t Conv2dArgs::out_height() const { return out_size(height, kernel_h, stride_h, pad_h); }
uint32_t Conv2dArgs::out_width() const { return out_size(width, kernel_w, stride_w, pad_w); }
uint64_t Conv2dArgs::flops() const {
  return 2ull * batch * out_channels * in_channels * kernel_h * kernel_w * out_height() * out_width();
}

// The direct kernel reads the input and the weights through texel views (one value per texel):
// their offsets must suit minTexelBufferOffsetAlignment and their lengths maxTexelBufferElements
// (65536 at the least, lavapipe 2^27); elsewhere the GEMM kernel takes the layer.
static bool direct_texels_fit(const gpu::Context& ctx, const Conv2dArgs& a) {
  const gpu::DeviceInfo& info = ctx.info();
  const uint64_t in = uint64_t(a.batch) * a.in_channels * a.height * a.width;
  const uint64_t w = uint64_t(a.out_channels) * a.in_channels * a.kernel_h * a.kernel_w;
  const VkDeviceSize align = std::max<VkDeviceSize>(info.min_texel_buffer_offset_alignment, 1);
  return info.uniform_texel_floats && in <= info.max_texel_buffer_elements && w <= info.max_texel_buffer_elements &&
         a.input.offset % align == 0 && a.weights.offset % align == 0;
}

Conv2dTiling conv2d_default_tiling(const gpu::Context& ctx, const Conv2dArgs& a) {
  // Portable work groups (docs/portability.md): 128 invocations and 16 KiB of shared memory unless
  // the device offers more.
  const uint32_t max_inv = std::min<uint32_t>(ctx.info().max_workgroup_invocations, ctx.info().max_workgroup_size[0]);
  const uint64_t pixels = uint64_t(a.out_height()) * a.out_width();
  Conv2dTiling t;
  // Measured on lavapipe (bench/bench_conv2d.cpp, both kernels in the same run): with weights read
  // a quad of k per texel, the direct kernel beats the shared-memory GEMM on every XFeat and ACE
  // layer there, 2-3x on the wide ones (XFeat 64 -> 128 s2 at 30x40 6.1 -> 2.7 ms, 128 -> 128 at
  // 15x20 12.3 -> 6.4 ms; ACE 256 -> 512 at 60x80 1447 -> 506 ms), since lavapipe turns every
  // shared-memory access into a loop over its SIMD lanes. 32 channels x 8 pixels per invocation
  // ran faster than 16 pixels on the wide layers (a register tile of 256 values); narrow layers
  // keep 16. On other devices (no GPU measured yet) the GEMM keeps the layers where its shared
  // tiles reuse data: over 32 output channels, unless a 3x3 layer of up to 64 covers a large image
  // (measured on lavapipe before the weight quads: 64 -> 64 at 60x80 55 -> 43 ms).
  const bool cpu = ctx.info().type == VK_PHYSICAL_DEVICE_TYPE_CPU;
  const bool few_channels = a.out_channels <= 32;
  const bool wide_image = a.out_channels <= 64 && a.kernel_h * a.kernel_w > 1 && pixels >= 4096;
  if ((cpu || few_channels || wide_image) && direct_texels_fit(ctx, a)) {
    t.kernel = Conv2dKernel::Direct;
    const uint32_t blocks = (a.out_channels + 31) / 32;
    t.direct_channels = (a.out_channels + blocks - 1) / blocks;
    t.direct_pixels = cpu ? std::clamp<uint32_t>(256 / t.direct_channels, 8, 16) : 16;
    // On a CPU one SIMD register of lanes per group: no lanes idle on small images, and one
    // variant per register tile, not four (lavapipe compiles each at its first dispatch, ~2 s).
    // Elsewhere 64 invocations, fewer on small images rather than groups of mostly idle lanes.
    if (cpu) {
      t.direct_invocations = std::clamp<uint32_t>(ctx.info().subgroup_size, 8, std::min<uint32_t>(64, max_inv));
    } else {
      t.direct_invocations = std::min<uint32_t>(64, max_inv);
      while (t.direct_invocations > 8 && ceil_div(pixels, t.direct_pixels) < 2ull * t.direct_invocations)
        t.direct_invocations /= 2;
    }
    return t;
  }
  // 128 x 128 blocks of 16 x 16 micro-tiles put 8 invocations on each row of the weight tile, so
  // on lavapipe the 8 lanes of a SIMD vector read the same weights (about 10 % less CPU time on
  // ACE's 128 -> 256 and 256 -> 256 layers); narrower layers would leave half such a block empty.
  t = a.out_channels >= 128 ? Conv2dTiling{128, 128, 8, 16, 16} : Conv2dTiling{64, 64, 16, 16, 16};
  while (t.invocations() > max_inv && t.block_n > t.tile_n) t.block_n /= 2;
  return t;
}

std::string conv2d_kernel_name(const gpu::Context& ctx, const Conv2dArgs& a) {
  const bool direct = conv2d_default_tiling(ctx, a).kernel == Conv2dKernel::Direct;
  return std::string(direct ? "conv2d_direct_" : "conv2d_gemm_") + dtype_suffix(a.dtype);
}

void conv2d(gpu::Stream& s, const Conv2dArgs& a, const Conv2dTiling* tiling) {
  gpu::Context& ctx = s.context();
  if (a.batch == 0 || a.in_channels == 0 || a.height == 0 || a.width == 0 || a.out_channels == 0)
    bad("empty shape (batch " + std::to_string(a.batch) + ", Cin " + std::to_string(a.in_channels) + ", H " +
        std::to_string(a.height) + ", W " + std::to_string(a.width) + ", Cout " + std::to_string(a.out_channels) + ")");
  if (a.kernel_h == 0 || a.kernel_w == 0 || a.stride_h == 0 || a.stride_w == 0) bad("kernel and stride must be >= 1");
  const uint32_t ho = a.out_height(), wo = a.out_width();
  if (ho == 0 || wo == 0)
    bad("kernel " + std::to_string(a.kernel_h) + "x" + std::to_string(a.kernel_w) + " does not fit the padded " +
        std::to_string(a.height) + "x" + std::to_string(a.width) + " input");
  require_dtype(ctx, a.dtype, "conv2d");

  const uint64_t in_elems = uint64_t(a.batch) * a.in_channels * a.height * a.width;
  const uint64_t out_elems = uint64_t(a.batch) * a.out_channels * ho * wo;
  const uint64_t w_elems = uint64_t(a.out_channels) * a.in_channels * a.kernel_h * a.kernel_w;
  checked_count(in_elems, "conv2d", "input");
  checked_count(out_elems, "conv2d", "output");
  checked_count(w_elems, "conv2d", "weights");
  const size_t es = dtype_bytes(a.dtype);
  const gpu::BufferRange input = checked_range(a.input, in_elems * es, "conv2d", "input");
  const gpu::BufferRange output = checked_range(a.output, out_elems * es, "conv2d", "output");
  const gpu::BufferRange weights = checked_range(a.weights, w_elems * 4, "conv2d", "weights");
  const bool has_bias = a.bias.buffer != nullptr;
  // Without a bias the weights are bound in its place (never read): every binding must be valid.
  const gpu::BufferRange bias = has_bias ? checked_range(a.bias, uint64_t(a.out_channels) * 4, "conv2d", "bias") : weights;
  if (overlap(input, output) || overlap(weights, output) || (has_bias && overlap(bias, output)))
    bad("the output range overlaps an input range");

  const Conv2dTiling t = tiling ? *tiling : conv2d_default_tiling(ctx, a);
  check_tiling(ctx, t);
  if (t.kernel == Conv2dKernel::Direct && !direct_texels_fit(ctx, a))
    fail(ErrorCode::Unsupported, "conv2d: the direct kernel needs the input and weights as texel views: offsets "
                                 "at multiples of minTexelBufferOffsetAlignment (" +
                                     std::to_string(ctx.info().min_texel_buffer_offset_alignment) +
                                     ") and at most maxTexelBufferElements values");
  if (t.kernel == Conv2dKernel::Direct)
    record_direct(s, a, t, input, weights, bias, output, has_bias);
  else
    record_gemm(s, a, t, input, weights, bias, output, has_bias);
}

}  // namespace focustune::nn
