#pragma once
// Iterative PnP: Levenberg-Marquardt on the squared pixel reprojection error, the rotation
// updated on SO(3) (R <- exp([w]x) R) so it never leaves the manifold. Plain least squares, like
// OpenCV's SOLVEPNP_ITERATIVE that DSAC* uses for refinement: robustness comes from the inlier
// selection around it (pose/ransac.h), not from the loss.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/camera.h"
#include "pose/p3p.h"

namespace focustune::pose {

struct RefineOptions {
  uint32_t max_iterations = 20;         // LM iterations (accepted or rejected steps)
  double min_relative_decrease = 1e-10; // stop when a step gains (or could gain) less than this
};

struct RefineStats {
  uint32_t iterations = 0;   // LM iterations run
  uint32_t points = 0;       // correspondences used
  double initial_cost = 0;   // sum of squared pixel errors before
  double final_cost = 0;     // and after (never larger: rejected steps are undone)
};

// Refines `pose` in place on the correspondences `indices` (all of them when empty). Fewer than
// 3 points or a singular system leave the pose as it was. A point that falls behind the camera
// (depth <= 1e-6) costs a large constant, so steps that push points behind are rejected.
RefineStats refine_pnp(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
                       const std::vector<uint32_t>& indices, const geometry::Intrinsics& K, CameraFromWorld* pose,
                       const RefineOptions& options = {});

// Rotation exp([w]x) (Rodrigues).
Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w);

}  // namespace focustune::pose
