#include "jobs/map_point_cloud.h"

#include <algorithm>

#include "common/error.h"
#include "debug/point_cloud.h"
#include "io/image_file.h"
#include "jobs/head_sources.h"
#include "localize/localizer.h"

namespace focustune::jobs {

std::vector<size_t> spaced_frames(size_t n, size_t count) {
  std::vector<size_t> idx;
  const size_t k = std::min(n, count);
  for (size_t i = 0; i < k; ++i) idx.push_back(i * n / k);
  return idx;
}

uint64_t write_point_cloud(gpu::Context& ctx, const scene::Dataset& frames, const PointCloudOptions& o,
                           const std::string& path) {
  localize::HeadSource source = localize::head_source_from_map(o.map);
  choose_backbone_weights(source, "", [&] { return o.backbone.weights; });
  source.backbone.precision = o.backbone.precision;
  localize::LocalizerOptions lo;
  lo.ransac.threshold_px = o.threshold_px;
  localize::Localizer localizer(ctx, source, lo);
  std::vector<debug::ColouredPoint> points;
  for (size_t i : spaced_frames(frames.frames.size(), o.frames)) {
    if (o.stop_requested && o.stop_requested())
      fail(ErrorCode::Interrupted, "map: interrupted while writing the debug point cloud; the map " + o.map +
                                       " was written, " + path + " was not");
    const scene::Frame& f = frames.frames[i];
    const image::RgbaImage img = io::load_image(f.image_path);
    const geometry::Intrinsics K = f.intrinsics(img.width, img.height);
    localize::Localization loc = localizer.localize(img, K);
    const debug::PredictedCells cells{std::move(loc.scene_coordinates), loc.cells_x, loc.cells_y, loc.height,
                                      loc.intrinsics};
    const std::vector<debug::ColouredPoint> kept =
        debug::frame_points(cells, img, K, f.camera_to_world, o.threshold_px);
    points.insert(points.end(), kept.begin(), kept.end());
  }
  debug::write_ply(path, points);
  return points.size();
}

}  // namespace focustune::jobs
