#include "nn/ops/patches.h"

#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "push_constants/patches.h"

namespace focustune::nn {

void patches(gpu::Stream& s, const PatchesArgs& a) {
  const std::string op = "patches";
  if (a.channels == 0 || a.in_h == 0 || a.in_w == 0 || a.out_h == 0 || a.out_w == 0 || a.kernel % 2 == 0)
    fail(ErrorCode::InvalidArgument, op + ": empty shape or even kernel");
  if (a.out_h > a.in_h || a.out_w > a.in_w) fail(ErrorCode::InvalidArgument, op + ": output larger than the input");
  gpu::Context& ctx = s.context();
  const uint64_t out_count = uint64_t(a.channels) * a.kernel * a.kernel * a.out_h * a.out_w;
  const auto in = checked_tensor(ctx, a.input, uint64_t(a.channels) * a.in_h * a.in_w, a.dtype, op, "input");
  const auto out = checked_tensor(ctx, a.output, out_count, a.dtype, op, "output");
  const push_constants::PatchesPush push{a.channels, a.in_h, a.in_w, a.out_h, a.out_w, a.kernel, in.first, out.first};
  const uint32_t local = local_size_1d(ctx);
  const gpu::Pipeline& p = ctx.pipeline({std::string("patches_") + dtype_suffix(a.dtype), {local, 1, 1}, {}, 0, 2, sizeof(push)});
  s.dispatch(p, {gpu::in(in.range), gpu::out(out.range)}, push, gpu::fold_groups(ceil_div(out_count, local), ctx),
             gpu::Work{0, double(out_count) * 2 * dtype_bytes(a.dtype)});
}

}  // namespace focustune::nn
