#pragma once
// The ACE / DSAC* dataset layout: split/rgb/*.{png,jpg}, split/poses/*.txt (4x4 camera-to-world,
// OpenCV axes), split/calibration/*.txt (a focal length, principal point at the image centre; or
// a 3x3 K). Also the pose and calibration file readers the other layouts share.
#include <string>

#include "scene/dataset.h"

namespace focustune::io {

// Frames of one split, sorted by image name. An image's pose and calibration files are found by
// its basename up to the first '.' ('frame-000000.color.jpg' <-> 'frame-000000.pose.txt',
// 'frame-000000.calibration.txt'), or, when that prefix is not unique among the images, by the
// name without its extension ('img.01.jpg' <-> 'img.01.txt'). Error(Io) naming the folder if
// rgb/, poses/ or calibration/ is missing or rgb/ has no images; Error(Format) naming the image
// when its pose or calibration file is missing, and naming the folder when poses/ or calibration/
// holds files of frames without an image; pose and calibration errors as below.
scene::Dataset read_ace_split(const std::string& dir);

// A 4x4 camera-to-world matrix, one row per line. Error(Format) with "file:line" when a value is
// not a finite number, a row has the wrong count, the last row is not 0 0 0 1 (within 1e-6) or
// the rotation is not orthonormal with determinant +1 (within 1e-3).
geometry::Pose read_pose_file(const std::string& path);
// The file read_pose_file reads: four rows of four values at full double precision.
std::string format_pose_file(const geometry::Pose& camera_to_world);

// True for the image files the readers take (.png, .jpg, .jpeg, any case).
bool is_image_name(const std::string& name);

// One value (the focal length: fx = fy = f, principal_point_is_centre) or nine (a 3x3 K, with no
// skew and last row 0 0 1). Fills `frame.K` and `frame.principal_point_is_centre`.
void read_calibration_file(const std::string& path, scene::Frame& frame);

// A pose as read from a file (any layout): Error(Format, "where: ...") unless finite with a
// rotation orthonormal within geometry::kRotationTolerance and determinant > 0.
void check_rigid_pose(const geometry::Pose& pose, const std::string& where);

}  // namespace focustune::io
