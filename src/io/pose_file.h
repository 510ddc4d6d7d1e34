#pragma once
// ACE's output pose file (docs/formats.md#ace-pose-file), which `focustune eval` writes and reads
// back for comparisons: one line per frame
//   name qw qx qy qz tx ty tz r_err_deg t_err_m inliers
// with the pose as world-to-camera (x_cam = R x_world + t, R from the unit quaternion). Inside
// focustune poses are camera-to-world; the conversion happens here only.
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/camera.h"

namespace focustune::io {

struct PoseRecord {
  std::string name;
  geometry::Pose camera_to_world = geometry::Pose::Identity();
  double rotation_error_deg = 0, translation_error_m = 0;  // against ground truth; NaN-free, 0 if none
  uint32_t inliers = 0;
};

// One line of the file (without the newline), full double precision.
std::string format_pose_record(const PoseRecord& r);
// `focustune localize`'s line, without ground truth: name qw qx qy qz tx ty tz inliers (the same
// world-to-camera fields).
std::string format_localization(const std::string& name, const geometry::Pose& camera_to_world, uint32_t inliers);
// Writes atomically; Error(Io) naming the path.
void write_pose_file(const std::string& path, const std::vector<PoseRecord>& records);
// Error(Format, "file:line: ...") for a wrong field count, a non-number, or a quaternion whose
// norm is not 1 within 1e-3.
std::vector<PoseRecord> read_pose_file_ace(const std::string& path);

}  // namespace focustune::io
