#include "mapping/train_heads.h"

#include <string>
#include <utility>

#include "common/error.h"
#include "common/number_text.h"
#include "mapping/resume.h"
#include "train/schedule.h"

namespace focustune::mapping {

namespace {

// What every head's training shares.
struct HeadRun {
  gpu::Context& ctx;
  const TrainingOptions& training;
  uint64_t seed;
  uint32_t clusters;
  TrainingCheckpoints& checkpoints;
  const MapMonitor& monitor;
  std::vector<records::TrainingRow>* curve;
  uint64_t done = 0, all = 0;  // iterations of all heads, for the progress
  uint64_t resumed_iterations = 0;
};

std::string which(const HeadRun& run, uint32_t c) {
  return run.clusters > 1 ? " (cluster " + std::to_string(c) + ")" : std::string();
}

// A head whose weights overflowed cannot be stored (the map writer refuses non-finite values):
// say why instead of letting the writer complain about a layer.
void refuse_overflowed(const HeadRun& run, const TrainedHead& trained, uint32_t c) {
  const head::Layer* l = head::first_non_finite_layer(trained.params);
  if (!l) return;
  run.checkpoints.remove();  // it holds the same overflowed weights; the advice below means a new run
  fail(ErrorCode::InvalidArgument,
       "map: training diverged" + which(run, c) + ": the head's weights are no longer finite (layer " + l->name +
           "; batch loss " + number_text(trained.first_loss) + " -> " + number_text(trained.final_loss) + "), so " +
           run.monitor.out() + " was not written; lower --max-lr (now " + number_text(run.training.max_lr) +
           ") or raise --batch (now " + std::to_string(trained.batch) + ")");
}

// Head `slot` of this run (its place in the checkpoint), of cluster `c`.
TrainedHead train_head(HeadRun& run, const TrainingBuffer& buffer, uint32_t slot, uint32_t c,
                       const head::HeadParams& init, uint64_t iterations) {
  TrainOnBufferOptions o;
  o.training = run.training;
  o.seed = run.seed;
  o.shuffle_stream = c;
  o.stop_requested = [&run] { return run.monitor.stop_requested(); };
  if (run.checkpoints.enabled()) {
    o.checkpoint_due = [&run] { return run.checkpoints.due(); };
    o.checkpoint = [&run](const TrainingProgress& current) { run.checkpoints.write(current); };
  }
  const auto record = [&run, c, iterations](uint64_t it, double loss, double valid) {
    if (run.curve) run.curve->push_back({c, it, train::one_cycle_lr(it, iterations, run.training.schedule()), loss, valid});
  };
  o.resume = run.checkpoints.resumed_head(slot);
  if (o.resume) {
    const TrainingHistory& h = o.resume->history;
    run.done += h.iterations();
    run.resumed_iterations += h.iterations();
    for (uint64_t it = 0; it < h.iterations(); ++it) record(it, h.loss[it], h.valid[it]);
  }
  o.on_iteration = [&](uint64_t it, uint64_t, double loss, double valid) {
    ++run.done;
    record(it, loss, valid);
    run.monitor.report({MapProgress::Phase::Train, run.done, run.all, loss, valid});
  };
  TrainedHead trained = [&] {
    try {
      return train_on_buffer(run.ctx, buffer, init, o);
    } catch (const Error& e) {
      if (e.code() != ErrorCode::Interrupted) throw;
      run.monitor.interrupted(e.what(), run.checkpoints.enabled() ? "; the progress is kept in " +
                                                                        run.checkpoints.file() +
                                                                        ", and the same command goes on from there"
                                                                  : std::string());
    }
  }();
  run.checkpoints.head_finished(std::move(trained.progress));
  refuse_overflowed(run, trained, c);
  return trained;
}

}  // namespace

TrainedHeads train_heads(gpu::Context& ctx, const TrainingBuffers& buffers, const std::vector<uint32_t>& clusters,
                         const Clustering& clustering,
                         const TrainingOptions& training, uint64_t seed, TrainingCheckpoints& checkpoints,
                         const MapMonitor& monitor, std::vector<records::TrainingRow>* curve,
                         const backbone::TailWeights* tail) {
  head::HeadSpec spec;
  spec.in_channels = buffers.at(0)->channels();
  if (tail) {
    spec.in_channels = tail->channels;
    spec.tail_inputs = tail->inputs;
    if (buffers.at(0)->channels() != tail->inputs)
      fail(ErrorCode::Internal, "training: the buffer holds " + std::to_string(buffers.at(0)->channels()) +
                                    " values an instance, the tail reads " + std::to_string(tail->inputs));
  }
  spec.width = training.head_width;
  HeadRun run{ctx, training, seed, uint32_t(clustering.means.size()), checkpoints, monitor, curve};
  std::vector<uint64_t> iterations;
  for (const auto& b : buffers) iterations.push_back(training_iterations(b->size(), training));
  for (uint64_t n : iterations) run.all += n;
  if (checkpoints.resumed())
    check_resumed_heads(checkpoints.file(), *checkpoints.resumed(), head::parameter_count(spec), iterations);
  TrainedHeads out;
  for (uint32_t k = 0; k < buffers.size(); ++k) {
    const uint32_t c = clusters.at(k);
    head::HeadParams init = head::init_head(spec, seed + c);
    if (tail) head::set_tail(init, tail->first, tail->first_bias, tail->second, tail->second_bias);
    init.mean = clustering.means[c];
    out.heads.push_back(train_head(run, *buffers[k], k, c, init, iterations[k]));
  }
  out.iterations = run.all;
  out.resumed_iterations = run.resumed_iterations;
  return out;
}

}  // namespace focustune::mapping
