#pragma once
// How well one localization's scene coordinates fit a pose, per feature cell: what the point
// cloud keeps and what the query pictures colour. The same test as RANSAC's inlier count: the
// scene coordinate projected with the pose and the resized image's intrinsics against the cell
// centre (8x + 4, 8y + 4), in pixels of the resized image.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/camera.h"

namespace focustune::debug {

// What a localizer predicted for one query image, per feature cell of the resized image it ran
// on (localize::Localization holds the same fields).
struct PredictedCells {
  // cells_x * cells_y world points (x, y, z), row-major; cell (x, y) belongs to pixel
  // (8x + 4, 8y + 4) of the resized image.
  std::vector<double> scene_coordinates;
  uint32_t cells_x = 0, cells_y = 0;
  uint32_t height = 0;              // rows of the resized image
  geometry::Intrinsics intrinsics;  // of the resized image
};

struct CellReprojection {
  Eigen::Vector3d point;          // the scene coordinate
  Eigen::Vector2d source_pixel;   // the cell centre in the original (not resized) image
  double error_px = 0;            // +inf when the point is not finite or behind the camera
};

// One entry per cell, row-major. `source_width`/`source_height` and `source_K` are the image
// and intrinsics the localizer was given; Error(Internal) when `cells` holds no coordinates.
std::vector<CellReprojection> reproject_cells(const PredictedCells& cells, uint32_t source_width,
                                              uint32_t source_height, const geometry::Intrinsics& source_K,
                                              const geometry::Pose& camera_to_world);

}  // namespace focustune::debug
