#include "mapping/train_on_buffer.h"

#include <algorithm>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/stopwatch.h"
#include "mapping/permutation.h"
#include "train/head_trainer.h"

namespace focustune::mapping {

uint64_t training_iterations(uint64_t buffer_size, const TrainOnBufferOptions& o) {
  const uint64_t batch = std::min<uint64_t>(o.batch, buffer_size);
  if (batch == 0) return 0;
  return std::max<uint64_t>(1, uint64_t(o.epochs) * (buffer_size / batch));
}

TrainedHead train_on_buffer(gpu::Context& ctx, const TrainingBuffer& buffer, const head::HeadParams& init,
                            const TrainOnBufferOptions& o) {
  if (buffer.size() == 0) fail(ErrorCode::InvalidArgument, "training: the buffer is empty");
  if (o.batch == 0 || o.epochs == 0) fail(ErrorCode::InvalidArgument, "training: batch and epochs must be positive");
  const uint32_t C = buffer.channels();
  if (init.spec.in_channels != C)
    fail(ErrorCode::InvalidArgument, "training: the head takes " + std::to_string(init.spec.in_channels) +
                                         " channels, the buffer holds " + std::to_string(C));
  TrainedHead out;
  const uint32_t size = static_cast<uint32_t>(buffer.size());
  const uint32_t batch = std::min(o.batch, size);
  const uint64_t per_epoch = std::max<uint64_t>(1, size / batch);
  const uint64_t total = training_iterations(size, o);
  out.iterations = total;
  out.batch = batch;

  train::HeadTrainerOptions topt;
  topt.max_batch = batch;
  topt.lr.max_lr = o.max_lr;
  train::HeadTrainer trainer(ctx, init, topt);
  TrainingHistory history;
  if (o.resume) {
    history = o.resume->history;
    if (history.iterations() > total || history.valid.size() != history.loss.size())
      fail(ErrorCode::InvalidArgument, "training: the progress to resume holds " +
                                           std::to_string(history.iterations()) + " iterations of " +
                                           std::to_string(total));
    trainer.restore_state(o.resume->state);
  }
  history.loss.reserve(total);
  history.valid.reserve(total);
  const auto save = [&] {
    if (o.checkpoint) o.checkpoint({history, trainer.download_state()});
  };
  const nn::DType bt = buffer.feature_type();
  const gpu::Buffer table = buffer.upload_visit_table();
  const uint32_t visit_count = static_cast<uint32_t>(buffer.visits().size());
  gpu::Buffer bf = ctx.create_buffer(VkDeviceSize(batch) * C * nn::dtype_bytes(bt), "training: batch features");
  gpu::Buffer bp = ctx.create_buffer(VkDeviceSize(batch) * 8, "training: batch pixels");
  gpu::Buffer bv = ctx.create_buffer(VkDeviceSize(batch) * 4, "training: batch visits");
  gpu::Buffer pairs_buffer = ctx.create_buffer(VkDeviceSize(batch) * 8, "training: batch pairs");

  train::HeadBatch hb;
  hb.size = batch;
  hb.features = {&bf};
  hb.feature_type = bt;
  hb.pixels = {&bp};
  hb.visits = {&bv};
  hb.visit_table = {&table};
  hb.visit_count = visit_count;

  const uint64_t chunk_capacity = buffer.chunk_capacity();
  const size_t chunks = buffer.chunks();
  std::vector<uint32_t> perm, pairs(size_t(batch) * 2), per_chunk(chunks + 1);
  gpu::Stream s(ctx);
  for (uint64_t it = history.iterations(); it < total; ++it) {
    if (o.stop_requested && o.stop_requested()) {
      save();
      fail(ErrorCode::Interrupted, "training interrupted at iteration " + std::to_string(it) + " of " +
                                       std::to_string(total));
    }
    const auto t_step = SteadyClock::now();
    const uint64_t epoch = it / per_epoch, k = it % per_epoch;
    if (k == 0 || perm.empty()) perm = permutation(size, o.seed, kShuffleStream + o.shuffle_stream, epoch);
    // (index in its chunk, slot) pairs, grouped by chunk so each chunk is one gather.
    std::fill(per_chunk.begin(), per_chunk.end(), 0u);
    for (uint32_t j = 0; j < batch; ++j) per_chunk[perm[k * batch + j] / chunk_capacity + 1]++;
    for (size_t c = 0; c < chunks; ++c) per_chunk[c + 1] += per_chunk[c];
    std::vector<uint32_t> fill(per_chunk.begin(), per_chunk.end() - 1);
    for (uint32_t j = 0; j < batch; ++j) {
      const uint32_t idx = perm[k * batch + j];
      const size_t c = idx / chunk_capacity;
      const uint32_t at = fill[c]++;
      pairs[2 * size_t(at)] = static_cast<uint32_t>(idx - buffer.chunk(c).first);
      pairs[2 * size_t(at) + 1] = j;
    }
    ctx.upload(pairs_buffer, pairs.data(), pairs.size() * 4);
    for (size_t c = 0; c < chunks; ++c) {
      const uint32_t count = per_chunk[c + 1] - per_chunk[c];
      if (count == 0) continue;
      const BufferChunk& ch = buffer.chunk(c);
      train::GatherArgs ga;
      ga.count = count;
      ga.channels = C;
      ga.feature_type = bt;
      ga.capacity = ch.capacity;
      ga.src_features = ch.features();
      ga.src_pixels = ch.pixels();
      ga.src_visits = ch.visits();
      ga.pairs = {&pairs_buffer, VkDeviceSize(per_chunk[c]) * 8, VkDeviceSize(count) * 8};
      ga.slots = batch;
      ga.dst_features = hb.features;
      ga.dst_pixels = hb.pixels;
      ga.dst_visits = hb.visits;
      train::gather_batch(s, ga);
    }
    trainer.step(s, hb, it, total);
    s.submit();
    const train::HeadStepStats st = trainer.download_stats();
    history.loss.push_back(st.mean_loss);
    history.valid.push_back(st.valid_fraction);
    out.step_seconds.push_back(seconds_since(t_step));
    if (o.on_iteration) o.on_iteration(it, total, st.mean_loss, st.valid_fraction);
    if (o.checkpoint_due && o.checkpoint_due()) save();
  }
  out.first_loss = history.loss.empty() ? 0 : history.loss.front();
  out.valid_fraction = history.valid.empty() ? 0 : history.valid.back();
  const size_t recent = std::min<size_t>(10, history.loss.size());
  for (size_t i = history.loss.size() - recent; i < history.loss.size(); ++i)
    out.final_loss += history.loss[i] / double(recent);
  out.params = trainer.download_params();
  if (o.checkpoint) out.progress = {std::move(history), trainer.download_state()};
  out.params.mean = init.mean;
  return out;
}

}  // namespace focustune::mapping
