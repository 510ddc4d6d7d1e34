#include "nn/ops/resize.h"

#include <string>

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "push_constants/resize_bilinear.h"

namespace focustune::nn {

void resize_bilinear(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, uint32_t batch, uint32_t channels,
                     uint32_t height, uint32_t width, uint32_t out_height, uint32_t out_width, DType in_type,
                     DType out_type) {
  const std::string op = "resize_bilinear";
  if (height == 0 || width == 0 || out_height == 0 || out_width == 0)
    fail(ErrorCode::InvalidArgument, op + ": sizes must be at least 1 (got " + std::to_string(height) + "x" +
                                         std::to_string(width) + " -> " + std::to_string(out_height) + "x" +
                                         std::to_string(out_width) + ")");
  const uint64_t planes = uint64_t(batch) * channels;
  if (planes == 0) return;
  const uint64_t n_in = planes * height * width, n_out = planes * out_height * out_width;
  gpu::Context& ctx = s.context();
  const ElementBinding bin = checked_tensor(ctx, in, n_in, in_type, op, "input");
  const ElementBinding bout = checked_tensor(ctx, out, n_out, out_type, op, "output");
  using Push = push_constants::ResizeBilinearPush;
  // fp32 scales, as PyTorch computes them for fp32 tensors, so sample positions agree bit for bit.
  const Push push{uint32_t(planes), height, width, out_height, out_width, float(height) / float(out_height),
                  float(width) / float(out_width), bin.first, bout.first};
  const uint32_t local = local_size_1d(ctx);
  const gpu::Pipeline& p =
      ctx.pipeline({io_variant("resize_bilinear", in_type, out_type), {local, 1, 1}, {}, 0, 2, sizeof(Push)});
  s.dispatch(p, {gpu::in(bin.range), gpu::out(bout.range)}, push, gpu::fold_groups(ceil_div(n_out, local), ctx));
}

}  // namespace focustune::nn
