#pragma once
// Everything a map is made from, grouped by the step that reads it: each step of map_scene.h
// takes its group, nothing copies fields from one struct into another. The defaults here are the
// only ones (ACE's and FocusTune's, docs/defaults.md); map_settings.h describes every member once
// for the command line, the checks and the records.
#include <cstdint>
#include <functional>
#include <string>

#include "backbone/backbone.h"
#include "image/augment.h"
#include "map/embedded_backbone.h"
#include "mapping/sampling_options.h"
#include "nn/precision.h"
#include "train/schedule.h"

namespace focustune::mapping {

// What to map.
struct InputOptions {
  std::string scene;        // an ACE split folder (SCENE/train)
  std::string sfm;          // COLMAP model folder (read for focus sampling only)
  uint32_t max_frames = 0;  // > 0: map only the first frames (by name): quick looks and tests
};

// The buffer fill: the augmented visits of the mapping frames and how many instances they leave.
struct FillOptions {
  uint64_t buffer = 8000000;  // training buffer instances, per cluster
  bool fit_buffer = false;    // fewer instances when `buffer` does not fit in GPU memory
  uint32_t height = 480;      // rows of the warped mapping images
  image::AugmentationRanges augmentation;
  uint32_t max_passes = 100;  // the fill stops after this many passes over tiny scenes
};

// ACE's head training, per head on its own buffer.
struct TrainingOptions {
  uint32_t head_width = 512;  // channels of the hidden layers
  uint32_t epochs = 16;
  uint32_t batch = 5120;                     // capped at the buffer's size
  double max_lr = train::OneCycle{}.max_lr;  // the one-cycle schedule's peak
  double warmup = train::OneCycle{}.pct_start;  // the share of the steps before the peak
  // Train the backbone's last two layers (XFeat's fusion.1 and fusion.2) with each head, from
  // XFeat's weights: the buffer holds fusion.0's 3x3 patches (576 values an instance, 9x the
  // descriptors') and the map stores the tuned layers as its heads' tail (head/head_spec.h).
  bool tune_backbone = false;
  // Their learning rate as a share of the head's (the same schedule, scaled).
  double tune_lr_scale = 0.1;

  train::OneCycle schedule() const {
    train::OneCycle c;
    c.max_lr = max_lr;
    c.pct_start = warmup;
    return c;
  }
};

// The RANSAC the map's queries use unless told otherwise, recorded in the map (its metadata's
// query_hypotheses / query_threshold): the settings its budget was chosen with on validation
// (tools/redkitchen_budgets.sh). 0: DSAC*'s (pose/ransac.h: 64 hypotheses, 10 px, one refinement).
struct QueryOptions {
  uint32_t hypotheses = 0;
  double threshold_px = 0;         // in pixels of the map's image rows
  double refine_threshold_px = 0;  // pose::RansacOptions::refine_threshold_px; 0: none
};

// The training's progress kept in a file (checkpoint.h), so an interrupted run goes on.
struct CheckpointOptions {
  // Non-empty: the file, written every `every_seconds` of training (0: every iteration) and when
  // stop_requested stops the run. When it exists at the start, mapping goes on from it: the same
  // settings are required (Error(InvalidArgument) naming the first that differs), the buffer is
  // filled again and must hash as it did, and the map written is the one an uninterrupted run
  // writes. It is removed once the map is written.
  std::string file;
  double every_seconds = 300;
};

// One cluster of a plan (map_plan.h) mapped alone, into a part map that `focustune merge` joins
// with the other clusters' into the map one process would have written.
struct PartOptions {
  std::string plan;      // the plan file; empty: map every cluster here
  uint32_t cluster = 0;  // with a plan: the cluster this run maps
};

// Pictures for a person (--debug-dir): the focus mask and sampled cells of the first `visits`
// visits (masks/*.png), the training curve (training.svg, training.tsv), with `buffer` each head's
// training buffer as NumPy arrays (bufferN_*.npy, about 4 x (C + 3) bytes per instance). Empty
// dir: none of it is downloaded or computed.
struct DebugOptions {
  std::string dir;
  uint32_t visits = 8;
  bool buffer = false;
};

struct MapProgress {
  enum class Phase { Fill, Train } phase = Phase::Fill;
  uint64_t done = 0, total = 0;  // Fill: instances in the buffers of their capacity; Train: iterations of all heads
  double loss = 0;               // Train: the last iteration's batch loss
  double valid = 0;              // Train: its share of valid predictions
};

struct MapOptions {
  InputOptions input;
  std::string out;  // the map file to write
  map::BackboneEmbedding embed_backbone = map::BackboneEmbedding::Auto;  // the weights inside the map
  // The weights are required here (the command finds the default). Mapping stores activations in
  // fp16 where the device has 16-bit storage.
  backbone::BackboneOptions backbone = [] {
    backbone::BackboneOptions b;
    b.precision = nn::Precision::Auto;
    return b;
  }();
  uint32_t clusters = 1;  // heads (an ensemble when > 1), one per cluster of mapping cameras
  uint64_t seed = 2089;   // of every random choice: the same inputs and seed give the same map
  SamplingOptions sampling;  // sampling_options.h: FocusTune's or ACE's cells
  FillOptions fill;
  TrainingOptions training;
  QueryOptions query;
  CheckpointOptions checkpoint;
  PartOptions part;
  DebugOptions debug;

  // Not settings: how the caller follows and stops the run.
  std::function<void(const MapProgress&)> progress;  // called per visit and per iteration
  // Polled per visit and per iteration; true stops mapping with Error(Interrupted) before the map
  // is written (SIGINT in the command).
  std::function<bool()> stop_requested;
  // Called once a checkpoint's settings have been accepted, with the iterations it had done,
  // before the buffer is filled again.
  std::function<void(uint64_t)> on_resume;
};

}  // namespace focustune::mapping
