#include "jobs/scene_inputs.h"

#include <memory>
#include <string>

#include "io/ace_dataset.h"
#include "io/colmap_model.h"
#include "io/image_file.h"
#include "io/sfm_match.h"

namespace focustune::jobs {

namespace {

scene::Dataset read_mapping_frames(const mapping::InputOptions& input) {
  scene::Dataset scene = io::read_ace_split(input.scene);
  if (input.max_frames > 0 && scene.frames.size() > input.max_frames) scene.frames.resize(input.max_frames);
  return scene;
}

}  // namespace

mapping::MapInputs read_map_inputs(const mapping::InputOptions& input, mapping::SamplingMode sampling,
                                   uint32_t clusters, uint64_t seed) {
  scene::Dataset frames = read_mapping_frames(input);
  for (const scene::Frame& f : frames.frames) io::check_image_decodes(f.image_path);
  std::optional<scene::SfmModel> model;
  std::vector<int32_t> model_image;
  if (sampling == mapping::SamplingMode::Focus) {
    model = io::read_colmap_model(input.sfm);
    // Every mapping frame needs its seeds; a frame the model lacks would silently sample nothing.
    model_image = io::match_frames_to_sfm(frames, *model, frames.frames.size()).model_image_of_frame;
  }
  // The paths are copied into the loader so it does not depend on where MapInputs moves.
  auto paths = std::make_shared<std::vector<std::string>>();
  for (const scene::Frame& f : frames.frames) paths->push_back(f.image_path);
  mapping::FrameImages images = [paths](uint32_t i) { return io::load_image(paths->at(i)); };
  return mapping::make_map_inputs(std::move(frames), std::move(images), std::move(model), std::move(model_image),
                                  clusters, seed, input.scene);
}

}  // namespace focustune::jobs
