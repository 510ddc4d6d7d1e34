#include "nn/ops/normalize.h"

#include <cmath>
#include <string>

#include "common/error.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "nn/ops/reduction_plan.h"
#include "push_constants/instance_norm_apply.h"
#include "push_constants/instance_norm_stats.h"

namespace focustune::nn {

namespace {
// std430 layout of `Moments` in shaders/include/moments.glsl.
struct Moments {
  uint32_t count;
  float mean, m2, unused;
};
static_assert(sizeof(Moments) == 16, "must match the shader's Moments stride");

using StatsPush = push_constants::InstanceNormStatsPush;
using ApplyPush = push_constants::InstanceNormApplyPush;
}  // namespace

VkDeviceSize instance_norm_scratch_bytes(const gpu::Context& ctx, uint32_t planes, uint32_t plane_size) {
  return plan_reduction(ctx, planes, plane_size, sizeof(Moments), false).scratch_bytes;
}

void instance_norm(gpu::Stream& s, gpu::BufferRange in, gpu::BufferRange out, gpu::BufferRange scratch, uint32_t batch,
                   uint32_t channels, uint32_t height, uint32_t width, DType in_type, DType out_type, float eps) {
  const std::string op = "instance_norm";
  if (height == 0 || width == 0) fail(ErrorCode::InvalidArgument, op + ": planes must not be empty");
  if (!(eps >= 0.0f) || !std::isfinite(eps))
    fail(ErrorCode::InvalidArgument, op + ": eps must be finite and >= 0, got " + std::to_string(eps));
  const uint64_t planes64 = uint64_t(batch) * channels;
  if (planes64 == 0) return;
  const uint32_t planes = checked_count(planes64, op, "batch x channels");
  const uint32_t plane_size = checked_count(uint64_t(height) * width, op, "plane");
  const uint32_t total = checked_count(planes64 * plane_size, op, "input");
  in = checked_range(in, uint64_t(total) * dtype_bytes(in_type), op, "input");
  out = checked_range(out, uint64_t(total) * dtype_bytes(out_type), op, "output");
  const bool same = in.offset == out.offset && in_type == out_type;
  if (in.buffer == out.buffer && !same && in.offset < out.offset + out.size && out.offset < in.offset + in.size)
    fail(ErrorCode::InvalidArgument, op + ": input and output overlap without being the same range");

  gpu::Context& ctx = s.context();
  require_dtype(ctx, in_type, "instance_norm");
  require_dtype(ctx, out_type, "instance_norm");
  const ReductionPlan plan = plan_reduction(ctx, planes, plane_size, sizeof(Moments), false);
  scratch = checked_range(scratch, plan.scratch_bytes, op, "scratch");
  checked_count(uint64_t(planes) * plan.chunks[0] * plan.per_group, op, "input rounded up to whole work groups");

  const uint32_t shared_bytes = plan.local * 12;  // count, mean, M2 per invocation
  const gpu::Pipeline& first = ctx.pipeline({std::string("instance_norm_stats_") + dtype_suffix(in_type),
                                             {plan.local, 1, 1},
                                             {},
                                             shared_bytes,
                                             2,
                                             sizeof(StatsPush)});
  const gpu::Pipeline& merge =
      ctx.pipeline({"instance_norm_merge", {plan.local, 1, 1}, {}, shared_bytes, 2, sizeof(StatsPush)});
  // The op's own input and output may start anywhere; scratch regions are aligned by the plan.
  const ElementBinding bin = element_binding(ctx, in, dtype_bytes(in_type), op, "input");
  const ElementBinding bout = element_binding(ctx, out, dtype_bytes(out_type), op, "output");
  ElementBinding src = bin;
  uint32_t src_cols = plane_size;
  for (size_t pass = 0; pass < plan.chunks.size(); ++pass) {
    const ElementBinding dst{plan_region(plan, scratch, pass, planes, sizeof(Moments)), 0};
    const StatsPush push{planes, src_cols, plan.chunks[pass], plan.per_group, src.first};
    s.dispatch(pass == 0 ? first : merge, {gpu::in(src.range), gpu::out(dst.range)}, push,
               gpu::fold_groups(uint64_t(planes) * plan.chunks[pass], ctx));
    src = dst;
    src_cols = plan.chunks[pass];
  }

  const ApplyPush push{total, plane_size, eps, bin.first, bout.first};
  const uint32_t local = local_size_1d(ctx);
  const gpu::Pipeline& apply =
      ctx.pipeline({io_variant("instance_norm_apply", in_type, out_type), {local, 1, 1}, {}, 0, 3, sizeof(ApplyPush)});
  // In place (in == out) needs nothing special: each invocation reads its element before writing it.
  s.dispatch(apply, {gpu::in(bin.range), gpu::in(src.range), gpu::out(bout.range)}, push,
             gpu::fold_groups(ceil_div(total, local), ctx));
}

}  // namespace focustune::nn
