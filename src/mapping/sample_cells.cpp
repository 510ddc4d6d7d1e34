#include "mapping/sample_cells.h"

#include <string>

#include "common/error.h"
#include "common/random.h"
#include "nn/ops/checked_args.h"
#include "nn/ops/launch.h"
#include "push_constants/gather_samples.h"
#include "push_constants/sample_cells.h"

namespace focustune::mapping {

SamplingKey sampling_key(uint64_t seed, uint64_t image, uint64_t pass) {
  CounterRng rng(seed, image, pass, 0x73616d70u /* "samp" */);
  const uint64_t x = rng.next();
  return {uint32_t(splitmix64(seed) >> 32), uint32_t(x ^ (x >> 32))};
}

void sample_cells(gpu::Stream& s, const SampleCellsArgs& a) {
  const std::string op = "sample_cells";
  if (a.cells == 0 || a.samples == 0) fail(ErrorCode::InvalidArgument, op + ": empty shape");
  gpu::Context& ctx = s.context();
  // 4-byte elements; DType::F32 only sizes them.
  const auto mask = nn::checked_tensor(ctx, a.mask, a.cells, nn::DType::F32, op, "mask");
  const auto list = nn::checked_tensor(ctx, a.list, a.cells, nn::DType::F32, op, "list");
  const auto sampled = nn::checked_tensor(ctx, a.sampled, a.samples, nn::DType::F32, op, "sampled");
  const auto counts = nn::checked_tensor(ctx, a.counts, 2, nn::DType::F32, op, "counts");
  const push_constants::SampleCellsPush push{a.cells,    a.samples,  a.key.seed,    a.key.stream,
                                             mask.first, list.first, sampled.first, counts.first};
  const uint32_t local = nn::local_size_1d(ctx);
  const gpu::Pipeline& p = ctx.pipeline({"sample_cells", {local, 1, 1}, {}, local * 4, 4, sizeof(push)});
  s.dispatch(p, {gpu::in(mask.range), gpu::inout(list.range), gpu::out(sampled.range), gpu::out(counts.range)}, push,
             {1, 1, 1});
}

void gather_samples(gpu::Stream& s, const GatherArgs& a) {
  const std::string op = "gather_samples";
  if (a.channels == 0 || a.cells == 0 || a.cells_x == 0 || a.cells % a.cells_x != 0)
    fail(ErrorCode::InvalidArgument, op + ": bad feature shape");
  if (a.count == 0) return;
  gpu::Context& ctx = s.context();
  const uint64_t total = nn::checked_count(uint64_t(a.count) * a.channels, op, "instances x channels");
  const auto feat = nn::checked_tensor(ctx, a.features, uint64_t(a.channels) * a.cells, a.feature_type, op, "features");
  const auto sampled =
      nn::checked_tensor(ctx, a.sampled, uint64_t(a.first_sample) + a.count, nn::DType::F32, op, "sampled");
  const auto counts = nn::checked_tensor(ctx, a.counts, 2, nn::DType::F32, op, "counts");
  const auto out_feat = nn::checked_tensor(ctx, a.out_features, total, a.out_type, op, "out features");
  const auto out_pix = nn::checked_tensor(ctx, a.out_pixels, uint64_t(a.count) * 2, nn::DType::F32, op, "out pixels");
  const auto out_vis = nn::checked_tensor(ctx, a.out_visits, a.count, nn::DType::F32, op, "out visits");
  const push_constants::GatherSamplesPush push{a.channels,     a.cells_x,     a.cells,       a.first_sample,
                                               a.count,        a.visit,       feat.first,    sampled.first,
                                               counts.first,   out_feat.first, out_pix.first, out_vis.first};
  const uint32_t local = nn::local_size_1d(ctx);
  const gpu::Pipeline& p = ctx.pipeline(
      {nn::io_variant("gather_samples", a.feature_type, a.out_type), {local, 1, 1}, {}, 0, 6, sizeof(push)});
  s.dispatch(p,
             {gpu::in(feat.range), gpu::in(sampled.range), gpu::in(counts.range), gpu::out(out_feat.range),
              gpu::out(out_pix.range), gpu::out(out_vis.range)},
             push, gpu::fold_groups(nn::ceil_div(total, local), ctx));
}

}  // namespace focustune::mapping
