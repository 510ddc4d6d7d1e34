#pragma once
// Mapping one scene end to end (docs/method.md), as a pipeline of steps, each in its own file and
// taking its group of the options (map_options.h):
//
//   the inputs           map_inputs.h      frames and their images, clusters, the SfM model (in memory)
//   plan the buffers     buffer_budget.h   what fits in GPU memory; a checkpoint to go on from (resume.h)
//   fill                 buffer_fill.h     augmented visits -> backbone -> focus mask -> sampled cells
//   train each head      train_heads.h     ACE's training, one head per cluster, checkpointed
//   write the map        scene_map.h       heads, backbone identity, metadata
//   debug output         map_observer.h    what --debug-dir pictures (the tools write the files)
//
// With options.part (a plan's cluster, map_plan.h) the run fills and trains that cluster's head
// alone, exactly as a whole run would, into a part map (scene_map.h) for merge_parts.h.
//
// With clusters > 1 the mapping cameras are split by hierarchical k-means (clusters.h) and each
// cluster gets its own buffer and head, with the cluster's mean camera centre as the head's mean.
// The fill is shared: one pass over the frames, each visit's features going into its cluster's
// buffer, instead of one full mapping run per cluster as the reference does. Reading a scene
// folder, the weights file and writing --debug-dir are the tools' (jobs/map_job.h), and so is the
// learnt point cloud, which needs a localizer.
#include <cstdint>
#include <vector>

#include "gpu/context.h"
#include "map/map_file.h"
#include "mapping/map_inputs.h"
#include "mapping/map_observer.h"
#include "mapping/map_options.h"

namespace focustune::mapping {

struct ClusterStats {
  uint64_t images = 0, instances = 0, iterations = 0;
  double final_loss = 0, valid_fraction = 0;
  bool diverged = false;  // see training_diverged()
};

// A head whose training ended far above where it started (final over 10x the first batch loss,
// or not finite) has diverged: Adam kept pushing weights the invalid-prediction term pulls one
// way until the outputs left any scene (seen at --max-lr 0.01, and at batch 1024 over 3,900
// iterations). Such a head localizes nothing.
bool training_diverged(double first_loss, double final_loss);

struct MapStats {
  double fill_seconds = 0, train_seconds = 0;
  // Medians of one visit's wall seconds (image decode to the samples committed) and of one
  // training iteration's of this run, over all heads (0 if none ran): what they cost once the
  // pipelines exist, unlike fill_seconds / visits and train_seconds / iterations.
  double median_visit_seconds = 0, median_step_seconds = 0;
  uint64_t iterations = 0;    // over all heads
  double first_loss = 0;      // the first iteration's batch loss (of the first head)
  double final_loss = 0;      // mean batch loss over the last (up to 10) iterations, averaged over heads
  double valid_fraction = 0;  // share of valid predictions in the last batch, averaged over heads
  double allowed_cell_fraction = 0;  // allowed cells over all cells of all visits
  uint64_t map_bytes = 0;
  uint64_t images = 0;     // mapping frames used
  uint64_t visits = 0;     // augmented visits processed
  uint64_t passes = 0;     // passes over the frames
  uint64_t instances = 0;  // in the training buffers when training started
  uint64_t cells = 0, allowed_cells = 0;  // feature cells of all visits, and those the mask allowed
  uint64_t buffer_capacity = 0;  // instances per cluster allocated: `buffer`, or fewer with fit_buffer
  uint64_t resumed_iterations = 0;  // done by earlier runs, from the checkpoint
  // train_seconds includes the training seconds of those runs; fill_seconds is this run's fill.
  bool diverged = false;      // any head's training diverged (the map is written anyway)
  std::vector<ClusterStats> clusters;
};

struct MappedScene {
  MapStats stats;
  map::Map map;  // also written to options.out when that is set
};

// options.backbone.in_memory must hold the weights (Error(InvalidArgument) otherwise, as for
// unusable options (check_map_options), focus sampling without a model, or a fill that yields no
// instance at all); Error(Io) naming options.out when it cannot be written. `observer` may be null.
MappedScene map_scene(gpu::Context& ctx, const MapInputs& inputs, const MapOptions& options,
                      MapObserver* observer = nullptr);

}  // namespace focustune::mapping
