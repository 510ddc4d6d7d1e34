#pragma once
// Mapping's inputs in memory: the posed frames, their split into clusters, each frame's image on
// demand and, for focus sampling, the SfM model with each frame's image in it. The tools read
// them from a scene folder and a COLMAP model (jobs/scene_inputs.h); an app hands them over
// through the C API (ft_mapper).
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "image/image.h"
#include "mapping/clusters.h"
#include "scene/dataset.h"
#include "scene/sfm_model.h"

namespace focustune::mapping {

// Frame i's pixels, decoded when the fill reaches it (a scene's frames need not fit in memory).
// Its errors are the fill's.
using FrameImages = std::function<image::RgbaImage(uint32_t frame)>;

struct MapInputs {
  scene::Dataset frames;
  FrameImages images;
  Clustering clustering;  // the head each frame feeds, and each head's mean camera centre
  std::optional<scene::SfmModel> model;  // focus sampling only
  std::vector<int32_t> model_image;      // per frame: its image in `model`, -1 without a model
  std::string plan_id;  // the plan (map_plan.h) the clustering comes from; empty: clustered here
};

// Clusters the frames' camera centres (clusters.h) and checks that everything fits together:
// Error(InvalidArgument) for no frame, more clusters than frames, a model_image list of another
// length or pointing outside the model. `origin` names the inputs in messages.
MapInputs make_map_inputs(scene::Dataset frames, FrameImages images, std::optional<scene::SfmModel> model,
                          std::vector<int32_t> model_image, uint32_t clusters, uint64_t seed,
                          const std::string& origin);

}  // namespace focustune::mapping
