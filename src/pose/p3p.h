#pragma once
// Minimal absolute pose from three bearing vectors (P3P), after Persson & Nordberg, "Lambda Twist:
// An Accurate Fast Robust Perspective Three Point (P3P) Solver" (ECCV 2018): the three distance
// equations |l_i y_i - l_j y_j|^2 = |x_i - x_j|^2 are combined into a degenerate conic (one real
// root of a cubic), which factors into two planes through the origin; each plane meets the
// remaining conic in at most two depth vectors, refined by Gauss-Newton. Up to four solutions.
#include <Eigen/Core>
#include <array>

namespace focustune::pose {

// World-to-camera rigid motion: x_cam = R * x_world + t (OpenCV axes, z forward). The public
// RANSAC API returns camera-to-world; internally the solvers work in this direction.
struct CameraFromWorld {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
};

// Bearing of a pixel (continuous coordinates, camera.h) for pinhole intrinsics, unit length.
inline Eigen::Vector3d bearing(double u, double v, double fx, double fy, double cx, double cy) {
  return Eigen::Vector3d((u - cx) / fx, (v - cy) / fy, 1.0).normalized();
}

// `bearings` need not be normalised (they are here). Returns the number of solutions written to
// `out` (0..4), all with the three points in front of the camera (positive depth) and finite.
// Degenerate input (coincident or collinear world points, parallel bearings) gives 0.
int solve_p3p(const std::array<Eigen::Vector3d, 3>& bearings, const std::array<Eigen::Vector3d, 3>& points,
              std::array<CameraFromWorld, 4>* out);

}  // namespace focustune::pose
