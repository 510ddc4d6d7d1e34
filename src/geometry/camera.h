#pragma once
// Camera conventions used everywhere inside focustune and at the API: poses are camera-to-world
// 4x4 matrices with OpenCV axes (x right, y down, z forward); pixel coordinates are continuous
// with pixel (i, j) covering [i, i+1) x [j, j+1), so its centre is (i + 0.5, j + 0.5) and a
// 640-wide image has its centre at x = 320. Conversions to other conventions happen at the file
// boundary (src/io), nowhere else.
#include <string>

#include <Eigen/Core>
#include <Eigen/LU>

namespace focustune::geometry {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;

  Eigen::Matrix3d matrix() const {
    Eigen::Matrix3d k;
    k << fx, 0, cx, 0, fy, cy, 0, 0, 1;
    return k;
  }
};

using Pose = Eigen::Matrix4d;  // camera-to-world

// Accepted deviation of a pose's rotation from orthonormal (files print 6 digits).
constexpr double kRotationTolerance = 1e-3;

// What keeps `pose` from being a rigid motion (non-finite values, a rotation off orthonormal by
// more than kRotationTolerance, a reflection), or "" when it is one.
inline std::string rigid_pose_problem(const Pose& pose) {
  if (!pose.allFinite()) return "the pose has non-finite values";
  const Eigen::Matrix3d r = pose.topLeftCorner<3, 3>();
  const double off = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (off > kRotationTolerance)
    return "the rotation is not orthonormal (max |R^T R - I| = " + std::to_string(off) + ", tolerance " +
           std::to_string(kRotationTolerance) + ")";
  const double det = r.determinant();
  if (det < 0) return "the rotation is a reflection (determinant " + std::to_string(det) + ")";
  return "";
}

}  // namespace focustune::geometry
