#pragma once
// Mapping's first step: the mapping frames, their split into clusters and, for focus sampling,
// the SfM model with each frame's image in it. Everything is read and checked before any GPU
// work, so a wrong folder, a frame that does not decode or a model that does not know a frame is
// reported in seconds.
#include <cstdint>
#include <optional>
#include <vector>

#include "io/dataset.h"
#include "io/sfm_model.h"
#include "mapping/clusters.h"
#include "mapping/map_options.h"

namespace focustune::mapping {

struct MapInputs {
  io::Dataset frames;     // sorted by name, InputOptions::max_frames applied
  Clustering clustering;  // the head each frame feeds, and each head's mean camera centre
  std::optional<io::SfmModel> model;  // focus sampling only
  std::vector<int32_t> model_image;   // per frame: its image in `model`, -1 without a model
};

// The split's frames, the first max_frames of them when set (also what the debug point cloud
// localizes). Error(Io/Format) naming the folder or file.
io::Dataset read_mapping_frames(const InputOptions& input);

// Error(Io/Format) naming the folder, file or model; Error(InvalidArgument) when a frame's image
// does not decode, there are more clusters than frames, or the model lacks a mapping frame.
MapInputs read_map_inputs(const InputOptions& input, SamplingMode sampling, uint32_t clusters, uint64_t seed);

}  // namespace focustune::mapping
