#include "mapping/train_on_buffer.h"

#include <algorithm>
#include <string>
#include <vector>

#include "common/error.h"
#include "common/stopwatch.h"
#include "mapping/permutation.h"
#include "train/head_trainer.h"

namespace focustune::mapping {

uint64_t training_iterations(uint64_t buffer_size, const TrainingOptions& o) {
  const uint64_t batch = std::min<uint64_t>(o.batch, buffer_size);
  if (batch == 0) return 0;
  return std::max<uint64_t>(1, uint64_t(o.epochs) * (buffer_size / batch));
}

namespace {

// The contiguous batch one iteration gathers from the buffer's chunks, and the (index in its
// chunk, slot) pairs that tell each chunk's gather what to copy.
struct BatchTensors {
  gpu::Buffer table, features, targets, pairs;
  uint32_t size = 0, visit_count = 0;
  nn::DType feature_type = nn::DType::F16;

  train::HeadBatch batch() const {
    return {size, {&features}, feature_type, {&targets}, {&table}, visit_count};
  }
};

BatchTensors batch_tensors(gpu::Context& ctx, const TrainingBuffer& buffer, uint32_t batch) {
  BatchTensors t;
  const nn::DType type = buffer.feature_type();
  t.table = buffer.upload_visit_table();
  t.features =
      ctx.create_buffer(VkDeviceSize(batch) * buffer.channels() * nn::dtype_bytes(type), "training: batch features");
  t.targets = ctx.create_buffer(VkDeviceSize(batch) * kTargetWords * 4, "training: batch targets");
  t.pairs = ctx.create_buffer(VkDeviceSize(batch) * 8, "training: batch pairs");
  t.size = batch;
  t.visit_count = static_cast<uint32_t>(buffer.visits().size());
  t.feature_type = type;
  return t;
}

// The pairs of the instances indices[0 .. batch), grouped by chunk so each chunk is one gather:
// chunk c's are pairs[2 * per_chunk[c] ..) up to per_chunk[c + 1].
void batch_pairs(const TrainingBuffer& buffer, const uint32_t* indices, uint32_t batch, std::vector<uint32_t>& pairs,
                 std::vector<uint32_t>& per_chunk) {
  const uint64_t chunk_capacity = buffer.chunk_capacity();
  std::fill(per_chunk.begin(), per_chunk.end(), 0u);
  for (uint32_t j = 0; j < batch; ++j) per_chunk[indices[j] / chunk_capacity + 1]++;
  for (size_t c = 0; c + 1 < per_chunk.size(); ++c) per_chunk[c + 1] += per_chunk[c];
  std::vector<uint32_t> fill(per_chunk.begin(), per_chunk.end() - 1);
  for (uint32_t j = 0; j < batch; ++j) {
    const uint32_t idx = indices[j];
    const size_t c = idx / chunk_capacity;
    const uint32_t at = fill[c]++;
    pairs[2 * size_t(at)] = static_cast<uint32_t>(idx - buffer.chunk(c).first);
    pairs[2 * size_t(at) + 1] = j;
  }
}

void record_gathers(gpu::Stream& s, const TrainingBuffer& buffer, const BatchTensors& t,
                    const std::vector<uint32_t>& per_chunk) {
  const train::HeadBatch batch = t.batch();
  for (size_t c = 0; c < buffer.chunks(); ++c) {
    const uint32_t count = per_chunk[c + 1] - per_chunk[c];
    if (count == 0) continue;
    const BufferChunk& ch = buffer.chunk(c);
    train::GatherArgs ga;
    ga.count = count;
    ga.channels = buffer.channels();
    ga.feature_type = buffer.feature_type();
    ga.capacity = ch.capacity;
    ga.src_features = ch.features();
    ga.src_targets = ch.targets();
    ga.pairs = {&t.pairs, VkDeviceSize(per_chunk[c]) * 8, VkDeviceSize(count) * 8};
    ga.slots = batch.size;
    ga.dst_features = batch.features;
    ga.dst_targets = batch.targets;
    train::gather_batch(s, ga);
  }
}

// The trainer, on the progress to go on from when there is one (its history is returned).
TrainingHistory start_training(train::HeadTrainer& trainer, const TrainOnBufferOptions& o, uint64_t total) {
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
  return history;
}

void finish(TrainedHead& out, TrainingHistory& history, const train::HeadTrainer& trainer, const head::HeadParams& init,
            const TrainOnBufferOptions& o) {
  out.first_loss = history.loss.empty() ? 0 : history.loss.front();
  out.valid_fraction = history.valid.empty() ? 0 : history.valid.back();
  const size_t recent = std::min<size_t>(10, history.loss.size());
  for (size_t i = history.loss.size() - recent; i < history.loss.size(); ++i)
    out.final_loss += history.loss[i] / double(recent);
  out.params = trainer.download_params();
  if (o.checkpoint) out.progress = {std::move(history), trainer.download_state()};
  out.params.mean = init.mean;
}

}  // namespace

TrainedHead train_on_buffer(gpu::Context& ctx, const TrainingBuffer& buffer, const head::HeadParams& init,
                            const TrainOnBufferOptions& o) {
  if (buffer.size() == 0) fail(ErrorCode::InvalidArgument, "training: the buffer is empty");
  if (o.training.batch == 0 || o.training.epochs == 0)
    fail(ErrorCode::InvalidArgument, "training: batch and epochs must be positive");
  if (init.spec.input_channels() != buffer.channels())
    fail(ErrorCode::InvalidArgument, "training: the head takes " + std::to_string(init.spec.input_channels()) +
                                         " channels, the buffer holds " + std::to_string(buffer.channels()));
  TrainedHead out;
  const uint32_t size = static_cast<uint32_t>(buffer.size());
  const uint32_t batch = std::min(o.training.batch, size);
  const uint64_t per_epoch = std::max<uint64_t>(1, size / batch);
  const uint64_t total = training_iterations(size, o.training);
  out.iterations = total;
  out.batch = batch;

  train::HeadTrainerOptions topt;
  topt.max_batch = batch;
  topt.lr = o.training.schedule();
  topt.tail_lr_scale = o.training.tune_lr_scale;
  train::HeadTrainer trainer(ctx, init, topt);
  TrainingHistory history = start_training(trainer, o, total);
  const auto save = [&] {
    if (o.checkpoint) o.checkpoint({history, trainer.download_state()});
  };
  BatchTensors tensors = batch_tensors(ctx, buffer, batch);
  std::vector<uint32_t> perm, pairs(size_t(batch) * 2), per_chunk(buffer.chunks() + 1);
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
    batch_pairs(buffer, &perm[k * batch], batch, pairs, per_chunk);
    ctx.upload(tensors.pairs, pairs.data(), pairs.size() * 4);
    record_gathers(s, buffer, tensors, per_chunk);
    trainer.step(s, tensors.batch(), it, total);
    s.submit();
    const train::HeadStepStats st = trainer.download_stats();
    history.loss.push_back(st.mean_loss);
    history.valid.push_back(st.valid_fraction);
    out.step_seconds.push_back(seconds_since(t_step));
    if (o.on_iteration) o.on_iteration(it, total, st.mean_loss, st.valid_fraction);
    if (o.checkpoint_due && o.checkpoint_due()) save();
  }
  finish(out, history, trainer, init, o);
  return out;
}

}  // namespace focustune::mapping
