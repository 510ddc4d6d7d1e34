#include "mapping/map_inputs.h"

#include <string>

#include "common/error.h"
#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/image_file.h"
#include "io/sfm_match.h"

namespace focustune::mapping {

io::Dataset read_mapping_frames(const InputOptions& input) {
  io::Dataset scene = io::read_ace_split(input.scene);
  if (input.max_frames > 0 && scene.frames.size() > input.max_frames) scene.frames.resize(input.max_frames);
  return scene;
}

MapInputs read_map_inputs(const InputOptions& input, SamplingMode sampling, uint32_t clusters, uint64_t seed) {
  MapInputs in;
  in.frames = read_mapping_frames(input);
  const size_t frames = in.frames.frames.size();
  for (const io::Frame& f : in.frames.frames) io::check_image_decodes(f.image_path);
  if (clusters > frames)
    fail(ErrorCode::InvalidArgument, "map: " + std::to_string(clusters) + " clusters for " + std::to_string(frames) +
                                         " mapping frames of " + input.scene);
  std::vector<Eigen::Vector3d> centres;
  for (const io::Frame& f : in.frames.frames) centres.push_back(f.camera_to_world.topRightCorner<3, 1>());
  in.clustering = cluster_cameras(centres, clusters, seed);
  in.model_image.assign(frames, -1);
  if (sampling == SamplingMode::Focus) {
    in.model = io::read_colmap_model(input.sfm);
    // Every mapping frame needs its seeds; a frame the model lacks would silently sample nothing.
    in.model_image = io::match_frames_to_sfm(in.frames, *in.model, frames).model_image_of_frame;
  }
  return in;
}

}  // namespace focustune::mapping
