#include "nn/ops/pool.h"

#include <string>

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "push_constants/avgpool.h"

namespace focustune::nn {

uint32_t pool_output_size(uint32_t in, uint32_t kernel, uint32_t stride) {
  if (kernel == 0 || stride == 0) fail(ErrorCode::InvalidArgument, "avg_pool2d: kernel and stride must be at least 1");
  if (kernel > in)
    fail(ErrorCode::InvalidArgument,
         "avg_pool2d: window of " + std::to_string(kernel) + " is larger than the input (" + std::to_string(in) + ")");
  return (in - kernel) / stride + 1;
}

void avg_pool2d(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, uint32_t batch, uint32_t channels,
                uint32_t height, uint32_t width, uint32_t kernel, uint32_t stride, DType in_type, DType out_type) {
  const std::string op = "avg_pool2d";
  const uint32_t out_h = pool_output_size(height, kernel, stride);
  const uint32_t out_w = pool_output_size(width, kernel, stride);
  const uint64_t planes = uint64_t(batch) * channels;
  if (planes == 0) return;
  const uint64_t n_in = planes * height * width, n_out = planes * out_h * out_w;
  gpu::Context& ctx = s.context();
  const ElementBinding bin = checked_tensor(ctx, in, n_in, in_type, op, "input");
  const ElementBinding bout = checked_tensor(ctx, out, n_out, out_type, op, "output");
  const push_constants::AvgpoolPush push{
      uint32_t(planes), height, width, out_h, out_w, kernel, stride, float(1.0 / (double(kernel) * kernel)),
      bin.first,        bout.first};
  const uint32_t local = local_size_1d(ctx);
  const gpu::Pipeline& p =
      ctx.pipeline({io_variant("avgpool", in_type, out_type), {local, 1, 1}, {}, 0, 2, sizeof(push)});
  s.dispatch(p, {gpu::in(bin.range), gpu::out(bout.range)}, push, gpu::fold_groups(ceil_div(n_out, local), ctx),
             gpu::Work{double(n_out) * kernel * kernel});
}

}  // namespace focustune::nn
