#include "nn/ops/copy_window.h"

#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "push_constants/copy_window.h"

namespace focustune::nn {

void copy_window(gpu::Stream& s, const WindowArgs& a) {
  const std::string op = "copy_window";
  if (a.planes == 0 || a.in_h == 0 || a.in_w == 0 || a.out_h == 0 || a.out_w == 0)
    fail(ErrorCode::InvalidArgument, op + ": empty shape");
  gpu::Context& ctx = s.context();
  const uint64_t out_count = uint64_t(a.planes) * a.out_h * a.out_w;
  const auto in = checked_tensor(ctx, a.input, uint64_t(a.planes) * a.in_h * a.in_w, a.in_type, op, "input");
  const auto out = checked_tensor(ctx, a.output, out_count, a.out_type, op, "output");
  const push_constants::CopyWindowPush push{a.planes,   a.in_h,     a.in_w,   a.out_h,  a.out_w,
                                            a.origin_y, a.origin_x, in.first, out.first};
  const uint32_t local = local_size_1d(ctx);
  const gpu::Pipeline& p =
      ctx.pipeline({io_variant("copy_window", a.in_type, a.out_type), {local, 1, 1}, {}, 0, 2, sizeof(push)});
  s.dispatch(p, {gpu::in(in.range), gpu::out(out.range)}, push, gpu::fold_groups(ceil_div(out_count, local), ctx));
}

}  // namespace focustune::nn
