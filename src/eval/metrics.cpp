#include "eval/metrics.h"

#include <Eigen/Core>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "common/statistics.h"

namespace focustune::eval {

PoseError pose_error(const geometry::Pose& est, const geometry::Pose& gt) {
  PoseError e;
  e.translation_m = (est.topRightCorner<3, 1>() - gt.topRightCorner<3, 1>()).norm();
  // R_est R_gt^T of the world-to-camera rotations = R_est_c2w^T R_gt_c2w: the same angle.
  Eigen::Matrix3d d = est.topLeftCorner<3, 3>().transpose() * gt.topLeftCorner<3, 3>();
  // Ground-truth rotations are often orthonormal only to ~1e-3 (7-Scenes), and a trace-based
  // angle of a slightly non-orthonormal matrix is off by a degree near zero. Like OpenCV's
  // Rodrigues (which ACE's evaluation uses), take the nearest rotation first, then the angle from
  // both its symmetric and antisymmetric parts, which stays accurate at small angles.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(d, Eigen::ComputeFullU | Eigen::ComputeFullV);
  d = svd.matrixU() * svd.matrixV().transpose();
  const Eigen::Vector3d axis(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1));
  e.rotation_deg = std::atan2(0.5 * axis.norm(), 0.5 * (d.trace() - 1.0)) * 180.0 / M_PI;
  return e;
}

Accuracy summarize(const std::vector<PoseError>& errors) {
  Accuracy a;
  a.frames = errors.size();
  if (errors.empty()) return a;
  std::vector<double> r, t;
  size_t n10 = 0, n5 = 0, n2 = 0, n1 = 0;
  for (const PoseError& e : errors) {
    r.push_back(e.rotation_deg);
    t.push_back(e.translation_m);
    n10 += e.translation_m < 0.10 && e.rotation_deg < 5;
    n5 += e.translation_m < 0.05 && e.rotation_deg < 5;
    n2 += e.translation_m < 0.02 && e.rotation_deg < 2;
    n1 += e.translation_m < 0.01 && e.rotation_deg < 1;
  }
  a.median_rotation_deg = median(std::move(r));
  a.median_translation_cm = median(std::move(t)) * 100;
  const double n = double(errors.size());
  a.pct_10cm_5deg = 100.0 * n10 / n;
  a.pct_5cm_5deg = 100.0 * n5 / n;
  a.pct_2cm_2deg = 100.0 * n2 / n;
  a.pct_1cm_1deg = 100.0 * n1 / n;
  return a;
}

}  // namespace focustune::eval
