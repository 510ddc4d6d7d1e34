#pragma once
// Mapping's training step: one head per cluster, each on its own buffer (train_on_buffer.h),
// started from the head init_head draws for the run's seed (cluster 0 draws exactly what a
// single-head map draws, so --clusters 1 changes nothing) with the cluster's mean camera centre,
// or from a checkpoint's saved progress.
#include <cstdint>
#include <vector>

#include "backbone/backbone.h"
#include "gpu/context.h"
#include "mapping/clusters.h"
#include "mapping/map_monitor.h"
#include "mapping/map_observer.h"
#include "mapping/map_options.h"
#include "mapping/train_on_buffer.h"
#include "mapping/training_buffer.h"
#include "mapping/training_checkpoints.h"

namespace focustune::mapping {

struct TrainedHeads {
  std::vector<TrainedHead> heads;   // in cluster order
  uint64_t iterations = 0;          // over all heads
  uint64_t resumed_iterations = 0;  // done by earlier runs (from the checkpoint)
};

// `curve` (MapObserver's training rows) receives every iteration's row when not null. Error(Interrupted) when
// the monitor says stop (the progress is in the checkpoint when there is one); Error(Format)
// when a checkpoint's heads do not fit this training; Error(InvalidArgument) when a head's
// weights overflowed (its checkpoint is removed: it holds the same weights).
// buffers[k] belongs to cluster clusters[k] (all of them, or a plan's part): its init, shuffle
// and mean are that cluster's, whatever else the run trains. `tail` (with
// training.tune_backbone): the backbone's layers each head's tail starts from; the buffers then
// hold the tail's inputs.
TrainedHeads train_heads(gpu::Context& ctx, const TrainingBuffers& buffers, const std::vector<uint32_t>& clusters,
                         const Clustering& clustering,
                         const TrainingOptions& training, uint64_t seed, TrainingCheckpoints& checkpoints,
                         const MapMonitor& monitor, std::vector<records::TrainingRow>* curve,
                         const backbone::TailWeights* tail = nullptr);

}  // namespace focustune::mapping
