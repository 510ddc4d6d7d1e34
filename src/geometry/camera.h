#pragma once
// Camera conventions used everywhere inside focustune and at the API: poses are camera-to-world
// 4x4 matrices with OpenCV axes (x right, y down, z forward); pixel coordinates are continuous
// with pixel (i, j) covering [i, i+1) x [j, j+1), so its centre is (i + 0.5, j + 0.5) and a
// 640-wide image has its centre at x = 320. Conversions to other conventions happen at the file
// boundary (src/io), nowhere else.
#include <Eigen/Core>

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

}  // namespace focustune::geometry
