#include "debug/point_cloud.h"

#include <algorithm>
#include <cmath>

namespace focustune::debug {

std::vector<ColouredPoint> frame_points(const PredictedCells& cells, const image::RgbaImage& img,
                                        const geometry::Intrinsics& K, const geometry::Pose& truth,
                                        double threshold_px) {
  std::vector<ColouredPoint> out;
  for (const CellReprojection& c : reproject_cells(cells, img.width, img.height, K, truth)) {
    if (!(c.error_px <= threshold_px)) continue;
    // The source pixel whose area holds the cell centre (continuous coordinates, camera.h).
    const int64_t x = std::clamp<int64_t>(int64_t(std::floor(c.source_pixel.x())), 0, int64_t(img.width) - 1);
    const int64_t y = std::clamp<int64_t>(int64_t(std::floor(c.source_pixel.y())), 0, int64_t(img.height) - 1);
    const uint32_t p = img.pixels[size_t(y) * img.width + size_t(x)];
    out.push_back({float(c.point.x()), float(c.point.y()), float(c.point.z()), uint8_t(p), uint8_t(p >> 8),
                   uint8_t(p >> 16)});
  }
  return out;
}

}  // namespace focustune::debug
