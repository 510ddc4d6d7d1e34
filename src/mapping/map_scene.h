#pragma once
// Mapping one scene end to end (DESIGN.md sections 1-2): the buffer fill (augmented visits of the
// mapping frames through the backbone, focus or uniform cell sampling into the training buffer),
// then ACE's head training on shuffled batches, then the map file. One head for now (no
// clusters): its mean is the mean camera centre of the mapping frames.
#include <cstdint>
#include <functional>
#include <string>

#include "gpu/context.h"
#include "image/augment.h"
#include "mapping/focus_mask.h"
#include "nn/dtype.h"

namespace focustune::mapping {

struct MapProgress {
  enum class Phase { Fill, Train } phase = Phase::Fill;
  uint64_t done = 0, total = 0;  // Fill: instances in the buffer of its capacity; Train: iterations
  double loss = 0;               // Train: the last iteration's batch loss
};

struct MapOptions {
  std::string scene;  // an ACE split folder (SCENE/train)
  std::string sfm;    // COLMAP model folder (read for focus sampling only)
  std::string out;    // the map file to write
  SamplingMode sampling = SamplingMode::Focus;
  SeedMode seeds = SeedMode::Observed;
  double radius = 5.0;             // px of the warped image
  uint64_t buffer = 8000000;       // training buffer instances
  uint32_t samples_per_image = 1024;
  uint32_t epochs = 16;
  uint32_t batch = 5120;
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
};

struct MapStats {
  double fill_seconds = 0, train_seconds = 0;
  uint64_t iterations = 0;
  double first_loss = 0;      // the first iteration's batch loss
  double final_loss = 0;      // mean batch loss over the last (up to 10) iterations
  double valid_fraction = 0;  // share of valid predictions in the last batch
  double allowed_cell_fraction = 0;  // allowed cells over all cells of all visits
  uint64_t map_bytes = 0;
  uint64_t images = 0;     // mapping frames used
  uint64_t visits = 0;     // augmented visits processed
  uint64_t passes = 0;     // passes over the frames
  uint64_t instances = 0;  // in the training buffer when training started
};

// Error(Io/Format) naming the scene folder or SfM model when they are missing or malformed;
// Error(InvalidArgument) for unusable options, frames the SfM model does not know, or a fill that
// yields no instance at all.
MapStats map_scene(gpu::Context& ctx, const MapOptions& options);

const char* sampling_name(SamplingMode m);  // "focus" / "uniform"
const char* seeds_name(SeedMode m);         // "observed" / "all-visible"

}  // namespace focustune::mapping
