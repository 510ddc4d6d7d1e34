#include "debug/cell_reprojection.h"

#include <limits>
#include <string>

#include "common/error.h"
#include "image/augment.h"

namespace focustune::debug {

std::vector<CellReprojection> reproject_cells(const PredictedCells& loc, uint32_t source_width,
                                              uint32_t source_height, const geometry::Intrinsics& source_K,
                                              const geometry::Pose& camera_to_world) {
  const size_t cells = size_t(loc.cells_x) * loc.cells_y;
  if (cells == 0 || loc.scene_coordinates.size() != cells * 3)
    fail(ErrorCode::Internal, "debug: the prediction holds " + std::to_string(loc.scene_coordinates.size()) +
                                  " scene coordinate values for " + std::to_string(cells) + " cells");
  // The localizer's resize, replanned: it maps the resized image's pixels back to the source's.
  const image::WarpPlan plan =
      image::plan_warp(source_width, source_height, source_K, loc.height, image::Augmentation{});
  const Eigen::Matrix3d r_cw = camera_to_world.topLeftCorner<3, 3>().transpose();
  const Eigen::Vector3d centre = camera_to_world.topRightCorner<3, 1>();
  const geometry::Intrinsics& K = loc.intrinsics;
  std::vector<CellReprojection> out(cells);
  for (size_t c = 0; c < cells; ++c) {
    CellReprojection& r = out[c];
    const Eigen::Vector2d pixel(8.0 * double(c % loc.cells_x) + 4.0, 8.0 * double(c / loc.cells_x) + 4.0);
    r.point = Eigen::Vector3d(loc.scene_coordinates[3 * c], loc.scene_coordinates[3 * c + 1],
                              loc.scene_coordinates[3 * c + 2]);
    r.source_pixel = plan.inverse_linear * pixel + plan.inverse_offset;
    r.error_px = std::numeric_limits<double>::infinity();
    const Eigen::Vector3d xc = r_cw * (r.point - centre);
    if (r.point.allFinite() && xc.z() > 1e-6)
      r.error_px = (Eigen::Vector2d(K.fx * xc.x() / xc.z() + K.cx, K.fy * xc.y() / xc.z() + K.cy) - pixel).norm();
  }
  return out;
}

}  // namespace focustune::debug
