#include "mapping/map_inputs.h"

#include <string>

#include "common/error.h"

namespace focustune::mapping {

MapInputs make_map_inputs(scene::Dataset frames, FrameImages images, std::optional<scene::SfmModel> model,
                          std::vector<int32_t> model_image, uint32_t clusters, uint64_t seed,
                          const std::string& origin) {
  const size_t n = frames.frames.size();
  if (n == 0) fail(ErrorCode::InvalidArgument, "map: " + origin + " has no mapping frame");
  if (!images) fail(ErrorCode::InvalidArgument, "map: " + origin + ": no way to read the frames' images");
  if (clusters > n)
    fail(ErrorCode::InvalidArgument, "map: " + std::to_string(clusters) + " clusters for " + std::to_string(n) +
                                         " mapping frames of " + origin);
  if (model_image.empty()) model_image.assign(n, -1);
  if (model_image.size() != n)
    fail(ErrorCode::InvalidArgument, "map: " + origin + ": " + std::to_string(model_image.size()) +
                                         " SfM image indices for " + std::to_string(n) + " frames");
  for (size_t i = 0; i < n; ++i) {
    const int32_t m = model_image[i];
    if (m < -1 || (m >= 0 && (!model || size_t(m) >= model->images.size())))
      fail(ErrorCode::InvalidArgument, "map: " + origin + ": frame " + std::to_string(i) + " points at SfM image " +
                                           std::to_string(m) + ", which the model does not have");
  }
  MapInputs in;
  std::vector<Eigen::Vector3d> centres;
  for (const scene::Frame& f : frames.frames) centres.push_back(f.camera_to_world.topRightCorner<3, 1>());
  in.clustering = cluster_cameras(centres, clusters, seed);
  in.frames = std::move(frames);
  in.images = std::move(images);
  in.model = std::move(model);
  in.model_image = std::move(model_image);
  return in;
}

}  // namespace focustune::mapping
