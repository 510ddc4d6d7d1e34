#include "nn/ops/elementwise.h"

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "push_constants/add.h"

namespace focustune::nn {

void add(gpu::Stream& s, gpu::BufferRange a, gpu::BufferRange b, gpu::BufferRange c, uint32_t n, DType dtype,
         bool relu) {
  if (n == 0) return;
  // Every binding starts at its own offset, so only n decides the width.
  const uint32_t q = quad_width(n);
  const push_constants::AddPush push{n / q, relu ? 1u : 0u};
  gpu::Context& ctx = s.context();
  const uint32_t local = local_size_1d(ctx);
  const std::string op = "add";
  a = checked_range(a, uint64_t(n) * dtype_bytes(dtype), op, "a");
  b = checked_range(b, uint64_t(n) * dtype_bytes(dtype), op, "b");
  c = checked_range(c, uint64_t(n) * dtype_bytes(dtype), op, "c");
  require_dtype(ctx, dtype, "add");
  const gpu::Pipeline& p =
      ctx.pipeline({quad_variant("add", q, dtype_suffix(dtype)), {local, 1, 1}, {}, 0, 3, sizeof(push)});
  s.dispatch(p, {gpu::in(a), gpu::in(b), gpu::out(c)}, push, gpu::fold_groups(ceil_div(push.n, local), ctx),
             gpu::Work{double(n)});
}

}  // namespace focustune::nn
