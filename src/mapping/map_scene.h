#pragma once
// Mapping one scene end to end (DESIGN.md sections 1-2): the buffer fill (augmented visits of the
// mapping frames through the backbone, focus or uniform cell sampling into the training buffer),
// then ACE's head training on shuffled batches, then the map file.
//
// With clusters > 1 the mapping cameras are split by hierarchical k-means (clusters.h) and each
// cluster gets its own buffer and head, with the cluster's mean camera centre as the head's
// mean. The fill is shared: one pass over the frames, each visit's backbone features going into
// its cluster's buffer, instead of one full mapping run per cluster as the reference does.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gpu/context.h"
#include "image/augment.h"
#include "mapping/focus_mask.h"
#include "nn/dtype.h"
#include "train/schedule.h"

namespace focustune::mapping {

struct MapProgress {
  enum class Phase { Fill, Train } phase = Phase::Fill;
  uint64_t done = 0, total = 0;  // Fill: instances in the buffers of their capacity; Train: iterations of all heads
  double loss = 0;               // Train: the last iteration's batch loss
  double valid = 0;              // Train: its share of valid predictions
};

struct MapOptions {
  std::string scene;  // an ACE split folder (SCENE/train)
  std::string sfm;    // COLMAP model folder (read for focus sampling only)
  std::string out;    // the map file to write
  SamplingMode sampling = SamplingMode::Focus;
  SeedMode seeds = SeedMode::Observed;
  double radius = 5.0;             // px of the warped image
  uint64_t buffer = 8000000;       // training buffer instances, per cluster
  bool fit_buffer = false;         // fewer instances when `buffer` does not fit in GPU memory
  uint32_t clusters = 1;           // heads (an ensemble when > 1)
  uint32_t samples_per_image = 1024;
  uint32_t epochs = 16;
  uint32_t batch = 5120;
  double max_lr = train::OneCycle{}.max_lr;  // peak learning rate of the one-cycle schedule
  uint64_t seed = 2089;
  std::string backbone = "xfeat";
  std::string weights;  // the backbone's weights file (required here; the command finds defaults)
  nn::DType activations = nn::DType::F32;  // the backbone's activation storage
  uint32_t height = 480;                   // rows of the warped mapping images
  uint32_t head_width = 512;
  image::AugmentationRanges augmentation;
  uint32_t max_passes = 100;  // the fill stops after this many passes over tiny scenes
  uint32_t max_frames = 0;    // > 0: map only the first frames (by name); tests and quick looks
  std::function<void(const MapProgress&)> progress;  // called per visit and per iteration
  // Polled per visit and per iteration; true stops mapping with Error(Interrupted) before
  // anything is written (SIGINT in the command).
  std::function<bool()> stop_requested;
  // Non-empty: pictures for a person go into this folder (--debug-dir): the focus mask and the
  // sampled cells of the first debug_visits visits (masks/*.png), the training curve
  // (training.svg, training.tsv) and the learnt scene coordinates of up to 30 mapping frames (points.ply).
  // Empty: none of it is downloaded or computed.
  std::string debug_dir;
  uint32_t debug_visits = 8;
  // Non-empty: the training's progress is kept in this file (mapping/checkpoint.h) every
  // checkpoint_seconds of training (0: after every iteration) and when stop_requested stops it.
  // When the file exists at the start, mapping goes on from it: the same settings are required
  // (Error(InvalidArgument) naming the first that differs), the buffer is filled again and must
  // hash as it did, and the map written is the one an uninterrupted run writes. The file is
  // removed once the map is written.
  std::string checkpoint;
  double checkpoint_seconds = 300;
  // Called once a checkpoint's settings have been accepted, with the iterations it had done,
  // before the buffer is filled again.
  std::function<void(uint64_t)> on_resume;
  // With debug_dir: each head's filled training buffer as NumPy arrays, bufferN_*.npy
  // (mapping/buffer_npy.h; about 4 x (C + 3) bytes per instance).
  bool debug_buffer = false;
};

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
  uint64_t buffer_capacity = 0;  // instances per cluster allocated: `buffer`, or fewer with fit_buffer
  uint64_t resumed_iterations = 0;  // done by earlier runs, from MapOptions::checkpoint
  // train_seconds includes the training seconds of those runs; fill_seconds is this run's fill.
  bool diverged = false;      // any head's training diverged (the map is written anyway)
  std::vector<ClusterStats> clusters;
};

// Error(Io/Format) naming the scene folder or SfM model when they are missing or malformed;
// Error(InvalidArgument) for unusable options, frames the SfM model does not know, or a fill that
// yields no instance at all.
MapStats map_scene(gpu::Context& ctx, const MapOptions& options);

const char* sampling_name(SamplingMode m);  // "focus" / "uniform"
const char* seeds_name(SeedMode m);         // "observed" / "all-visible"

}  // namespace focustune::mapping
