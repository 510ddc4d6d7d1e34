#pragma once
// A sparse SfM model as the FocusTune mask needs it (images with poses and intrinsics, 3D points,
// which points each image observes), whatever file it came from (COLMAP, NVM). Everything here is
// already in focustune conventions (geometry/camera.h): camera-to-world poses, OpenCV axes,
// pixel (i, j) covering [i, i+1); the readers convert.
#include <cstdint>
#include <string>
#include <vector>

#include <cmath>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geometry/camera.h"

namespace focustune::scene {

struct SfmCamera {
  uint32_t width = 0, height = 0;  // 0 when the file does not say (NVM)
  geometry::Intrinsics K;
  // False when only a focal length is known (NVM without FixedK): K.cx, K.cy are 0 until
  // set_image_size() puts them at the image centre.
  bool principal_point_known = true;
  std::string model;           // COLMAP model name ("PINHOLE", "OPENCV", ...), or "NVM"
  std::vector<double> params;  // the file's parameters as written, distortion included (NVM: f, k)
};

struct SfmImage {
  std::string name;  // as written in the model (COLMAP: relative to its image folder)
  geometry::Pose camera_to_world = geometry::Pose::Identity();
  int32_t camera = -1;  // index into SfmModel::cameras
  int64_t source_id = -1;  // the id the file gave it (COLMAP IMAGE_ID, NVM camera index)
  // One entry per observation, in file order: the index into SfmModel::points and where it was
  // seen, in pixels (same convention as K; for a camera without principal_point_known, relative
  // to the image centre until set_image_size()). A point may be observed twice by one image.
  std::vector<uint32_t> observed_points;
  std::vector<Eigen::Vector2d> observed_xy;
};

struct SfmModel {
  std::string path;  // what it was read from
  std::vector<SfmCamera> cameras;
  std::vector<SfmImage> images;
  std::vector<Eigen::Vector3d> points;
};

// Once the size of `model.images[image]` is known (from the image file), puts an unknown
// principal point at the image centre and shifts its observations to match. No-op when known.
inline void set_image_size(SfmModel& model, size_t image, uint32_t width, uint32_t height) {
  SfmImage& im = model.images.at(image);
  SfmCamera& cam = model.cameras.at(static_cast<size_t>(im.camera));
  cam.width = width;
  cam.height = height;
  if (cam.principal_point_known) return;
  cam.K.cx = width / 2.0;
  cam.K.cy = height / 2.0;
  cam.principal_point_known = true;
  for (Eigen::Vector2d& xy : im.observed_xy) xy += Eigen::Vector2d(cam.K.cx, cam.K.cy);
}

// Accepted deviation of a file's quaternion norm from 1 (files print 6-17 digits).
constexpr double kQuaternionNormTolerance = 1e-3;

// Pose helpers for readers: a world-to-camera rotation (quaternion w x y z, already checked to
// be near unit norm; normalised here) with translation t (x_cam = R x_world + t) or with camera
// centre c, as camera-to-world.
inline Eigen::Matrix3d rotation_from_quaternion(const Eigen::Vector4d& q_wxyz) {
  return Eigen::Quaterniond(q_wxyz[0], q_wxyz[1], q_wxyz[2], q_wxyz[3]).normalized().toRotationMatrix();
}

inline geometry::Pose pose_from_world_to_camera(const Eigen::Vector4d& q_wxyz, const Eigen::Vector3d& t) {
  const Eigen::Matrix3d r = rotation_from_quaternion(q_wxyz);
  geometry::Pose p = geometry::Pose::Identity();
  p.topLeftCorner<3, 3>() = r.transpose();
  p.topRightCorner<3, 1>() = -r.transpose() * t;
  return p;
}

inline geometry::Pose pose_from_rotation_and_centre(const Eigen::Vector4d& q_wxyz, const Eigen::Vector3d& centre) {
  geometry::Pose p = geometry::Pose::Identity();
  p.topLeftCorner<3, 3>() = rotation_from_quaternion(q_wxyz).transpose();
  p.topRightCorner<3, 1>() = centre;
  return p;
}

// The error text for a quaternion whose norm is off, or "" when it is fine.
inline std::string quaternion_norm_problem(const Eigen::Vector4d& q_wxyz) {
  const double n = q_wxyz.norm();
  if (std::abs(n - 1.0) <= kQuaternionNormTolerance) return {};
  return "quaternion (" + std::to_string(q_wxyz[0]) + ", " + std::to_string(q_wxyz[1]) + ", " +
         std::to_string(q_wxyz[2]) + ", " + std::to_string(q_wxyz[3]) + ") has norm " + std::to_string(n) +
         ", expected 1";
}

}  // namespace focustune::scene
