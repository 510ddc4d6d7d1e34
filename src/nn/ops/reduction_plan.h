#pragma once
// How reduce_sum and instance_norm split a long reduction into passes with bounded work per work
// group, and where their partial results live in the caller's scratch range.
//
// Pass i reduces each of `rows` rows of chunks[i - 1] entries (the input's `cols` for pass 0)
// into chunks[i] = ceil(chunks[i - 1] / per_group) partials, one work group per partial; the last
// pass leaves one per row. Partials ping-pong between two regions of the scratch range, each
// offset aligned for binding. Pass 0 dominates: its partials are the largest, later passes
// shrink by per_group each.
#include <algorithm>
#include <cstdint>
#include <vector>

#include "gpu/context.h"
#include "nn/ops/launch.h"

namespace focustune::nn {

struct ReductionPlan {
  uint32_t local = 0;            // work-group size of every pass
  uint32_t per_group = 0;        // entries one work group reduces
  std::vector<uint32_t> chunks;  // partials per row after each pass; the last is 1
  VkDeviceSize region_offset[2] = {0, 0};
  VkDeviceSize region_bytes[2] = {0, 0};
  VkDeviceSize scratch_bytes = 0;  // at least 4, so a caller can always allocate it

  // Where pass i writes (when it does not write the op's output).
  uint32_t region_of_pass(size_t pass) const { return static_cast<uint32_t>(pass % 2); }
};

// `partial_bytes`: the size of one partial (a float for sums, a moments record for
// normalisation). With `last_pass_to_output` the last pass writes the op's output, so needs no
// scratch of its own.
inline ReductionPlan plan_reduction(const gpu::Context& ctx, uint64_t rows, uint64_t cols, VkDeviceSize partial_bytes,
                                    bool last_pass_to_output) {
  ReductionPlan plan;
  plan.local = local_size_1d(ctx);
  // 16 entries per invocation: long enough runs to hide memory latency, short enough that the
  // sequential fp32 part of the accumulation stays small.
  plan.per_group = plan.local * 16;
  uint64_t c = std::max<uint64_t>(cols, 1);
  do {
    c = ceil_div(c, plan.per_group);
    plan.chunks.push_back(static_cast<uint32_t>(c));
  } while (c > 1);
  const size_t scratch_passes = plan.chunks.size() - (last_pass_to_output ? 1 : 0);
  for (size_t i = 0; i < scratch_passes; ++i) {
    const uint32_t r = plan.region_of_pass(i);
    plan.region_bytes[r] = std::max<VkDeviceSize>(plan.region_bytes[r], rows * plan.chunks[i] * partial_bytes);
  }
  const VkDeviceSize align = std::max<VkDeviceSize>(ctx.info().min_storage_buffer_offset_alignment, 4);
  plan.region_offset[1] = ceil_div(plan.region_bytes[0], align) * align;
  plan.scratch_bytes = std::max<VkDeviceSize>(plan.region_offset[1] + plan.region_bytes[1], 4);
  return plan;
}

// The sub-range of `scratch` holding pass `pass`'s partials (rows x chunks[pass]).
inline gpu::BufferRange plan_region(const ReductionPlan& plan, gpu::BufferRange scratch, size_t pass, uint64_t rows,
                                    VkDeviceSize partial_bytes) {
  const uint32_t r = plan.region_of_pass(pass);
  return {scratch.buffer, scratch.offset + plan.region_offset[r], rows * plan.chunks[pass] * partial_bytes};
}

}  // namespace focustune::nn
