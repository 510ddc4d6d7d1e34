#include "io/pose_file.h"

#include <Eigen/Geometry>
#include <cstdio>

#include "storage/atomic_file.h"
#include "scene/sfm_model.h"
#include "storage/text_lines.h"

namespace focustune::io {

namespace {

// "qw qx qy qz tx ty tz" of the world-to-camera transform.
std::string world_to_camera_fields(const geometry::Pose& camera_to_world) {
  const Eigen::Matrix3d r_cw = camera_to_world.topLeftCorner<3, 3>().transpose();
  const Eigen::Vector3d t = -r_cw * camera_to_world.topRightCorner<3, 1>();
  Eigen::Quaterniond q(r_cw);
  q.normalize();
  if (q.w() < 0) q.coeffs() *= -1;  // one of the two equivalent signs, always the same one
  char buf[256];
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g", q.w(), q.x(), q.y(), q.z(), t.x(), t.y(),
                t.z());
  return buf;
}

}  // namespace

std::string format_pose_record(const PoseRecord& r) {
  char buf[128];
  std::snprintf(buf, sizeof buf, " %.17g %.17g %u", r.rotation_error_deg, r.translation_error_m, r.inliers);
  return r.name + " " + world_to_camera_fields(r.camera_to_world) + buf;
}

std::string format_localization(const std::string& name, const geometry::Pose& camera_to_world, uint32_t inliers) {
  return name + " " + world_to_camera_fields(camera_to_world) + " " + std::to_string(inliers);
}

void write_pose_file(const std::string& path, const std::vector<PoseRecord>& records) {
  std::string text;
  for (const PoseRecord& r : records) text += format_pose_record(r) + "\n";
  storage::write_file_atomically(path, text);
}

std::vector<PoseRecord> read_pose_file_ace(const std::string& path) {
  storage::TextLines lines(path);
  std::vector<PoseRecord> out;
  while (lines.next_data()) {
    storage::Fields f(lines);
    PoseRecord r;
    r.name = std::string(f.token("the frame name"));
    Eigen::Vector4d q;
    for (int k = 0; k < 4; ++k) q[k] = f.number("a quaternion component");
    Eigen::Vector3d t;
    for (int k = 0; k < 3; ++k) t[k] = f.number("a translation component");
    const std::string problem = scene::quaternion_norm_problem(q);
    if (!problem.empty()) lines.fail(problem);
    r.camera_to_world = scene::pose_from_world_to_camera(q, t);
    r.rotation_error_deg = f.number("the rotation error");
    r.translation_error_m = f.number("the translation error");
    const uint64_t inl = f.count("the inlier count");
    if (inl > 0xffffffffull) lines.fail("inlier count out of range");
    r.inliers = uint32_t(inl);
    f.expect_end("the inlier count");
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace focustune::io
