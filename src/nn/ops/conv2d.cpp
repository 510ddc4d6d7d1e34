#include "nn/ops/conv2d.h"

#include <algorithm>
#include <string>

#include "common/error.h"
#include "nn/ops/launch.h"

namespace focustune::nn {

namespace {

uint32_t out_size(uint32_t in, uint32_t kernel, uint32_t stride, uint32_t pad) {
  const uint64_t padded = uint64_t(in) + 2ull * pad;
  if (stride == 0 || kernel == 0 || padded < kernel) return 0;
  return static_cast<uint32_t>((padded - kernel) / stride + 1);
}

[[noreturn]] void bad(const std::string& what) { fail(ErrorCode::InvalidArgument, "conv2d: " + what); }

// Checks that `r` holds `bytes` and trims it to exactly them, so the descriptor and the hazard
// tracker cover what the kernel touches rather than the rest of a larger buffer.
gpu::BufferRange fit(gpu::BufferRange r, uint64_t bytes, const char* what) {
  if (!r.buffer || !r.buffer->valid()) bad(std::string(what) + " is an empty buffer");
  const uint64_t total = r.buffer->size();
  if (r.offset >= total) bad(std::string(what) + " offset " + std::to_string(r.offset) + " is past the end of '" +
                             r.buffer->name() + "'");
  if (r.size != VK_WHOLE_SIZE && r.size > total - r.offset)
    bad(std::string(what) + " range overruns buffer '" + r.buffer->name() + "'");
  const uint64_t available = r.size == VK_WHOLE_SIZE ? total - r.offset : r.size;
  if (available < bytes)
    bad(std::string(what) + " holds " + std::to_string(available) + " bytes, the shape needs " + std::to_string(bytes));
  r.size = bytes;
  return r;
}

bool overlap(const gpu::BufferRange& a, const gpu::BufferRange& b) {
  return a.buffer == b.buffer && a.offset < b.offset + b.size && b.offset < a.offset + a.size;
}

// Every shader index is a 32-bit unsigned integer.
void check_indexable(uint64_t elements, const char* what) {
  if (elements > 0xffffffffull)
    bad(std::string(what) + " has " + std::to_string(elements) + " elements, more than 32-bit indexing allows");
}

void check_tiling(const gpu::Context& ctx, const Conv2dTiling& t) {
  const auto& info = ctx.info();
  if (t.block_k == 0 || t.tile_m == 0 || t.tile_n == 0 || t.tile_m % 4 != 0 || t.tile_n % 4 != 0 ||
      t.block_m == 0 || t.block_n == 0 || t.block_m % t.tile_m != 0 || t.block_n % t.tile_n != 0)
    fail(ErrorCode::InvalidArgument,
         "conv2d: tiling needs micro-tiles in multiples of 4 and blocks in multiples of the micro-tile");
  if (t.invocations() > info.max_workgroup_invocations || t.invocations() > info.max_workgroup_size[0] ||
      t.shared_bytes() > info.max_shared_memory)
    fail(ErrorCode::Unsupported, "conv2d: tiling of " + std::to_string(t.invocations()) + " invocations and " +
                                     std::to_string(t.shared_bytes()) + " bytes of shared memory exceeds " +
                                     info.name + "'s limits");
}

}  // namespace

uint32_t Conv2dArgs::out_height() const { return out_size(height, kernel_h, stride_h, pad_h); }
uint32_t Conv2dArgs::out_width() const { return out_size(width, kernel_w, stride_w, pad_w); }
uint64_t Conv2dArgs::flops() const {
  return 2ull * batch * out_channels * in_channels * kernel_h * kernel_w * out_height() * out_width();
}

Conv2dTiling conv2d_default_tiling(const gpu::Context& ctx, const Conv2dArgs& a) {
  // Portable work groups (DESIGN.md section 5): 128 invocations and 16 KiB of shared memory unless
  // the device offers more.
  const uint32_t max_inv = std::min<uint32_t>(ctx.info().max_workgroup_invocations, ctx.info().max_workgroup_size[0]);
  const uint32_t pixels = a.out_height() * a.out_width();
  Conv2dTiling t;
  if (a.out_channels <= 8) {
    t = {8, 128, 8, 8, 8};
  } else if (a.out_channels <= 32) {
    t = {32, 64, 16, 8, 8};
  } else {
    t = {64, 64, 16, 16, 16};
  }
  (void)pixels;
  while (t.invocations() > max_inv && t.block_n > t.tile_n) t.block_n /= 2;
  return t;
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
  check_indexable(in_elems, "input");
  check_indexable(out_elems, "output");
  check_indexable(w_elems, "weights");
  const size_t es = dtype_bytes(a.dtype);
  const gpu::BufferRange input = fit(a.input, in_elems * es, "input");
  const gpu::BufferRange output = fit(a.output, out_elems * es, "output");
  const gpu::BufferRange weights = fit(a.weights, w_elems * 4, "weights");
  const bool has_bias = a.bias.buffer != nullptr;
  // Without a bias the weights are bound in its place (never read): every binding must be valid.
  const gpu::BufferRange bias = has_bias ? fit(a.bias, uint64_t(a.out_channels) * 4, "bias") : weights;
  if (overlap(input, output) || overlap(weights, output) || (has_bias && overlap(bias, output)))
    bad("the output range overlaps an input range");

  const Conv2dTiling t = tiling ? *tiling : conv2d_default_tiling(ctx, a);
  check_tiling(ctx, t);

  struct Push {
    uint32_t batch, cin, h, w;
    uint32_t cout, ho, wo;
    uint32_t stride_y, stride_x, pad_y, pad_x;
    uint32_t relu, has_bias;
    uint32_t tiles_m, tiles_n;
  };
  static_assert(sizeof(Push) == 15 * 4, "matches the shader's push-constant block");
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
             gpu::fold_groups(uint64_t(a.batch) * tiles_m * tiles_n, ctx));
}

}  // namespace focustune::nn
