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
  const auto draws = nn::checked_tensor(ctx, a.draws, draws_words(a.samples), nn::DType::F32, op, "draws");
  const push_constants::SampleCellsPush push{a.cells,    a.samples,  a.key.seed, a.key.stream,
                                             mask.first, list.first, draws.first};
  const uint32_t local = nn::local_size_1d(ctx);
  const gpu::Pipeline& p = ctx.pipeline({"sample_cells", {local, 1, 1}, {}, local * 4, 3, sizeof(push)});
  s.dispatch(p, {gpu::in(mask.range), gpu::inout(list.range), gpu::out(draws.range)}, push, {1, 1, 1});
}

void gather_samples(gpu::Stream& s, const GatherArgs& a) {
  const std::string op = "gather_samples";
  if (a.channels == 0 || a.cells == 0 || a.cells_x == 0 || a.cells % a.cells_x != 0)
    fail(ErrorCode::InvalidArgument, op + ": bad feature shape");
  if (a.count == 0) return;
  gpu::Context& ctx = s.context();
  const uint64_t total = nn::checked_count(uint64_t(a.count) * a.channels, op, "instances x channels");
  const auto feat = nn::checked_tensor(ctx, a.features, uint64_t(a.channels) * a.cells, a.feature_type, op, "features");
  const auto draws =
      nn::checked_tensor(ctx, a.draws, draws_words(a.first_sample + a.count), nn::DType::F32, op, "draws");
  const auto out_feat = nn::checked_tensor(ctx, a.out_features, total, a.out_type, op, "out features");
  const auto out_targets =
      nn::checked_tensor(ctx, a.out_targets, uint64_t(a.count) * 3, nn::DType::F32, op, "out targets");
  const push_constants::GatherSamplesPush push{a.channels, a.cells_x,   a.cells,        a.first_sample,
                                               a.count,    a.visit,     feat.first,     draws.first,
                                               out_feat.first, out_targets.first};
  const uint32_t local = nn::local_size_1d(ctx);
  const gpu::Pipeline& p = ctx.pipeline(
      {nn::io_variant("gather_samples", a.feature_type, a.out_type), {local, 1, 1}, {}, 0, 4, sizeof(push)});
  // It reads only the sampled cells of the feature map it binds whole.
  const gpu::Work work{0, double(total) * double(nn::dtype_bytes(a.feature_type) + nn::dtype_bytes(a.out_type)) +
                              double(a.count) * (4 + 12)};
  s.dispatch(p, {gpu::in(feat.range), gpu::in(draws.range), gpu::out(out_feat.range), gpu::out(out_targets.range)},
             push, gpu::fold_groups(nn::ceil_div(total, local), ctx), work);
}

}  // namespace focustune::mapping
