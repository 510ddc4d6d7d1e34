#include "io/colmap_writer.h"

#include <Eigen/Geometry>
#include <cstdio>
#include <filesystem>
#include <unordered_set>

#include "common/error.h"
#include "storage/atomic_file.h"
#include "io/colmap_model.h"

namespace focustune::io {

namespace {

std::string g17(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

std::string camera_line(const scene::SfmCamera& cam, size_t index, const std::string& where) {
  const std::string id = std::to_string(index + 1);
  if (cam.width == 0 || cam.height == 0)
    fail(ErrorCode::InvalidArgument, where + ": camera " + id + " has no image size (scene::set_image_size first)");
  std::string line = id + " ";
  const int n = colmap_model_param_count(cam.model);
  if (n >= 0 && static_cast<size_t>(n) == cam.params.size()) {
    line += cam.model + " " + std::to_string(cam.width) + " " + std::to_string(cam.height);
    for (double p : cam.params) line += " " + g17(p);
    return line;
  }
  if (!cam.principal_point_known)
    fail(ErrorCode::InvalidArgument, where + ": camera " + id + " has no principal point (scene::set_image_size first)");
  if (!(cam.K.fx > 0) || !(cam.K.fy > 0))
    fail(ErrorCode::InvalidArgument, where + ": camera " + id + " has a focal length <= 0");
  return line + "PINHOLE " + std::to_string(cam.width) + " " + std::to_string(cam.height) + " " + g17(cam.K.fx) + " " +
         g17(cam.K.fy) + " " + g17(cam.K.cx) + " " + g17(cam.K.cy);
}

// "QW QX QY QZ TX TY TZ" of x_cam = R x_world + t.
std::string world_to_camera(const geometry::Pose& camera_to_world) {
  const Eigen::Matrix3d r = camera_to_world.topLeftCorner<3, 3>().transpose();
  const Eigen::Vector3d t = -r * camera_to_world.topRightCorner<3, 1>();
  Eigen::Quaterniond q(r);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;
  return g17(q.w()) + " " + g17(q.x()) + " " + g17(q.y()) + " " + g17(q.z()) + " " + g17(t.x()) + " " + g17(t.y()) +
         " " + g17(t.z());
}

}  // namespace

void write_colmap_text_model(const scene::SfmModel& model, const std::string& dir, const ColmapWriteOptions& options) {
  namespace fs = std::filesystem;
  const std::string where = "COLMAP model '" + dir + "'";
  const size_t n_images = model.images.size();
  std::vector<uint32_t> ids = options.image_ids;
  if (ids.empty())
    for (size_t i = 0; i < n_images; ++i) ids.push_back(static_cast<uint32_t>(i + 1));
  if (ids.size() != n_images)
    fail(ErrorCode::InvalidArgument, where + ": " + std::to_string(ids.size()) + " image ids for " +
                                         std::to_string(n_images) + " images");
  std::unordered_set<uint32_t> seen;
  for (uint32_t id : ids)
    if (id == 0 || !seen.insert(id).second)
      fail(ErrorCode::InvalidArgument, where + ": image id " + std::to_string(id) + " is 0 or given twice");

  std::string cameras = "# Camera list with one line of data per camera:\n"
                        "#   CAMERA_ID, MODEL, WIDTH, HEIGHT, PARAMS[]\n"
                        "# Number of cameras: " + std::to_string(model.cameras.size()) + "\n";
  for (size_t c = 0; c < model.cameras.size(); ++c) cameras += camera_line(model.cameras[c], c, where) + "\n";

  // Each point's track lists (image id, index of the observation in that image's POINTS2D).
  std::vector<std::string> tracks(model.points.size());
  size_t observations = 0;
  std::string images = "# Image list with two lines of data per image:\n"
                       "#   IMAGE_ID, QW, QX, QY, QZ, TX, TY, TZ, CAMERA_ID, NAME\n"
                       "#   POINTS2D[] as (X, Y, POINT3D_ID)\n"
                       "# Number of images: " + std::to_string(n_images) + "\n";
  for (size_t i = 0; i < n_images; ++i) {
    const scene::SfmImage& im = model.images[i];
    if (im.camera < 0 || static_cast<size_t>(im.camera) >= model.cameras.size())
      fail(ErrorCode::InvalidArgument, where + ": image '" + im.name + "' has no camera");
    if (im.name.empty() || im.name.find_first_of("\n\r") != std::string::npos)
      fail(ErrorCode::InvalidArgument, where + ": image " + std::to_string(i) + " has an empty or multi-line name");
    if (im.observed_points.size() != im.observed_xy.size())
      fail(ErrorCode::InvalidArgument, where + ": image '" + im.name + "' has points and coordinates of unequal count");
    images += std::to_string(ids[i]) + " " + world_to_camera(im.camera_to_world) + " " + std::to_string(im.camera + 1) +
              " " + im.name + "\n";
    std::string points2d;
    for (size_t k = 0; k < im.observed_points.size(); ++k) {
      const uint32_t p = im.observed_points[k];
      if (p >= model.points.size())
        fail(ErrorCode::InvalidArgument, where + ": image '" + im.name + "' observes point " + std::to_string(p) +
                                             ", the model has " + std::to_string(model.points.size()));
      if (k) points2d += " ";
      points2d += g17(im.observed_xy[k].x()) + " " + g17(im.observed_xy[k].y()) + " " + std::to_string(p + 1);
      tracks[p] += " " + std::to_string(ids[i]) + " " + std::to_string(k);
      ++observations;
    }
    images += points2d + "\n";
  }

  std::string points = "# 3D point list with one line of data per point:\n"
                       "#   POINT3D_ID, X, Y, Z, R, G, B, ERROR, TRACK[] as (IMAGE_ID, POINT2D_IDX)\n"
                       "# Number of points: " + std::to_string(model.points.size()) + ", observations: " +
                       std::to_string(observations) + "\n";
  for (size_t p = 0; p < model.points.size(); ++p) {
    const Eigen::Vector3d& x = model.points[p];
    points += std::to_string(p + 1) + " " + g17(x.x()) + " " + g17(x.y()) + " " + g17(x.z()) + " 128 128 128 0" +
              tracks[p] + "\n";
  }

  const fs::path root = dir;
  storage::write_file_atomically((root / "cameras.txt").string(), cameras);
  storage::write_file_atomically((root / "images.txt").string(), images);
  storage::write_file_atomically((root / "points3D.txt").string(), points);
}

}  // namespace focustune::io
