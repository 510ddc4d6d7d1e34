#pragma once
// Relocalization accuracy as ACE's evaluation reports it (docs/defaults.md#metrics): translation
// error = distance between the camera centres; rotation error = the angle of R_est R_gt^T; medians
// are the element n/2 of the sorted errors (common/statistics.h); shares count frames with both
// errors strictly below the thresholds.
#include <cstddef>
#include <vector>

#include "geometry/camera.h"

namespace focustune::eval {

struct PoseError {
  double rotation_deg = 0, translation_m = 0;
};

PoseError pose_error(const geometry::Pose& estimate, const geometry::Pose& truth);

struct Accuracy {
  size_t frames = 0;
  double median_rotation_deg = 0, median_translation_cm = 0;
  double pct_10cm_5deg = 0, pct_5cm_5deg = 0, pct_2cm_2deg = 0, pct_1cm_1deg = 0;  // percent
};

// Frames that failed to localize are given as infinite errors: they count in `frames` and push
// the medians up, never down.
Accuracy summarize(const std::vector<PoseError>& errors);

}  // namespace focustune::eval
