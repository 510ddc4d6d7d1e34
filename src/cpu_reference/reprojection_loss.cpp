#include "cpu_reference/reprojection_loss.h"

#include <cmath>

#include <Eigen/LU>

namespace focustune::cpu_reference {

namespace {
double sign(double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); }
}  // namespace

LossValue reprojection_loss(const Eigen::Vector3d& x, const LossInstance& in, double w, const train::LossConstants& k) {
  LossValue r;
  const Eigen::Vector3d c = in.rotation * x + in.translation;
  const Eigen::Vector3d p = in.K * c;
  const bool z_clamped = p.z() < k.depth_min;
  const double pz = z_clamped ? k.depth_min : p.z();
  const Eigen::Vector2d u(p.x() / pz, p.y() / pz);
  const Eigen::Vector2d d = u - in.target;
  r.error = std::abs(d.x()) + std::abs(d.y());
  r.valid = c.z() >= k.depth_min && c.z() <= k.depth_max && r.error <= k.max_error;
  if (r.valid) {
    const double t = std::tanh(r.error / w);
    r.loss = w * t;
    const double de = 1 - t * t;
    // d e / d p: through u = p_xy / p_z (p_z only where not clamped).
    Eigen::Vector3d dp(sign(d.x()) / pz, sign(d.y()) / pz, 0.0);
    if (!z_clamped) dp.z() = -(sign(d.x()) * p.x() + sign(d.y()) * p.y()) / (pz * pz);
    r.gradient = de * (in.rotation.transpose() * (in.K.transpose() * dp));
  } else {
    const Eigen::Vector3d target_c = k.depth_target * (in.K.inverse() * Eigen::Vector3d(in.target.x(), in.target.y(), 1));
    const Eigen::Vector3d diff = c - target_c;
    r.loss = diff.cwiseAbs().sum();
    const Eigen::Vector3d s(sign(diff.x()), sign(diff.y()), sign(diff.z()));
    r.gradient = in.rotation.transpose() * s;
  }
  return r;
}

}  // namespace focustune::cpu_reference
