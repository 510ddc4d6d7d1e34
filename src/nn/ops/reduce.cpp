#include "nn/ops/reduce.h"

#include <string>

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "nn/ops/reduction_plan.h"
#include "push_constants/reduce_sum.h"

namespace focustune::nn {

namespace {
using Push = push_constants::ReduceSumPush;
}  // namespace

VkDeviceSize reduce_sum_scratch_bytes(const gpu::Context& ctx, uint32_t rows, uint32_t cols) {
  return plan_reduction(ctx, rows, cols, sizeof(float), true).scratch_bytes;
}

void reduce_sum_rows(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, gpu::BufferRange scratch, uint32_t rows,
                     uint32_t cols, DType in_type, float scale) {
  const std::string op = "reduce_sum";
  if (rows == 0) return;
  gpu::Context& ctx = s.context();
  out = checked_range(out, uint64_t(rows) * sizeof(float), op, "output");
  if (cols == 0) {
    s.fill(out, 0u);  // the bits of 0.0f
    return;
  }
  const uint64_t n = uint64_t(rows) * cols;
  checked_count(n, op, "input");
  in = checked_range(in, n * dtype_bytes(in_type), op, "input");
  require_dtype(ctx, in_type, "reduce_sum");
  const ReductionPlan plan = plan_reduction(ctx, rows, cols, sizeof(float), true);
  scratch = checked_range(scratch, plan.scratch_bytes, op, "scratch");
  // Groups are indexed in 32 bits (row * chunks + chunk) and so are segment ends.
  checked_count(uint64_t(rows) * plan.chunks[0] * plan.per_group, op, "input rounded up to whole work groups");

  const gpu::Pipeline& first = ctx.pipeline(
      {std::string("reduce_sum_") + dtype_suffix(in_type), {plan.local, 1, 1}, {}, plan.local * 4, 2, sizeof(Push)});
  const gpu::Pipeline& later =
      ctx.pipeline({"reduce_sum_f32", {plan.local, 1, 1}, {}, plan.local * 4, 2, sizeof(Push)});
  // The op's own input and output may start anywhere; scratch regions are aligned by the plan.
  ElementBinding src = element_binding(ctx, in, dtype_bytes(in_type), op, "input");
  const ElementBinding final_dst = element_binding(ctx, out, sizeof(float), op, "output");
  uint32_t src_cols = cols;
  for (size_t pass = 0; pass < plan.chunks.size(); ++pass) {
    const bool last = pass + 1 == plan.chunks.size();
    const ElementBinding dst =
        last ? final_dst : ElementBinding{plan_region(plan, scratch, pass, rows, sizeof(float)), 0};
    const Push push{rows, src_cols, plan.chunks[pass], plan.per_group, last ? scale : 1.0f, src.first, dst.first};
    // The input binding may hold more than the rows: count what is summed and written.
    const double values = double(rows) * src_cols;
    const gpu::Work work{values, values * double(pass == 0 ? dtype_bytes(in_type) : 4) + 4.0 * rows * plan.chunks[pass]};
    s.dispatch(pass == 0 ? first : later, {gpu::in(src.range), gpu::out(dst.range)}, push,
               gpu::fold_groups(uint64_t(rows) * plan.chunks[pass], ctx), work);
    src = dst;
    src_cols = plan.chunks[pass];
  }
}

void reduce_sum(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, gpu::BufferRange scratch, uint32_t n,
                DType in_type, float scale) {
  reduce_sum_rows(s, in, out, scratch, 1, n, in_type, scale);
}

}  // namespace focustune::nn
