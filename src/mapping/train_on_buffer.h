#pragma once
// ACE's head training on one filled training buffer (docs/method.md).
// Epochs of seeded permutations of the buffer's instances, each batch gathered from the buffer's
// chunks and fed to one HeadTrainer step (one submit per iteration).
#include <cstdint>
#include <functional>
#include <vector>

#include "gpu/context.h"
#include "head/head_spec.h"
#include "mapping/map_options.h"
#include "mapping/training_buffer.h"
#include "train/training_state.h"

namespace focustune::mapping {

using train::TrainingHistory;
using train::TrainingProgress;

struct TrainOnBufferOptions {
  TrainingOptions training;     // epochs, batch and peak learning rate (head_width is the head's)
  uint64_t seed = 0;            // the run's (MapOptions::seed): the epoch shuffles
  uint64_t shuffle_stream = 0;  // separates the shuffles of several heads trained with one seed
  // Called after each iteration with (iteration, iterations, its batch loss, its valid share).
  std::function<void(uint64_t, uint64_t, double, double)> on_iteration;
  // Polled before each iteration; true stops training with Error(Interrupted).
  std::function<bool()> stop_requested;
  // Non-null: go on from this progress (its history.iterations() first iterations are done; its
  // state replaces the initial head) instead of starting over. Error(InvalidArgument) when it
  // holds more iterations than this training runs.
  const TrainingProgress* resume = nullptr;
  // Polled after each iteration; when it says so, `checkpoint` gets the progress. `checkpoint`
  // also gets it when stop_requested stops the training, before Error(Interrupted).
  std::function<bool()> checkpoint_due;
  std::function<void(const TrainingProgress&)> checkpoint;
};

struct TrainedHead {
  head::HeadParams params;  // the trained weights, with the initial head's mean
  uint64_t iterations = 0;
  uint32_t batch = 0;       // the batch size used
  double first_loss = 0;    // the first iteration's batch loss
  double final_loss = 0;    // mean batch loss over the last (up to 10) iterations
  double valid_fraction = 0;  // share of valid predictions in the last batch
  // Wall seconds of each iteration this run made (batch gather, step, loss read back; not the
  // trainer's setup nor checkpoint writes): the steady per-step cost, apart from the first
  // iteration's pipeline creation.
  std::vector<double> step_seconds;
  // With options.checkpoint set: the finished training's history and final state, which a map
  // checkpoint keeps for the heads already trained.
  TrainingProgress progress;
};

// Iterations it will run: epochs * floor(size / batch), at least 1.
uint64_t training_iterations(uint64_t buffer_size, const TrainingOptions& training);

// Error(InvalidArgument) for an empty buffer or a head whose input size is not the buffer's.
TrainedHead train_on_buffer(gpu::Context& ctx, const TrainingBuffer& buffer, const head::HeadParams& init,
                            const TrainOnBufferOptions& options);

}  // namespace focustune::mapping
