#include "pose/pnp_refine.h"

#include <Eigen/Dense>
#include <cmath>

#include "common/error.h"

namespace focustune::pose {

namespace {

constexpr double kMinDepth = 1e-6;
// Larger than any squared error of a point we refine on (inliers are within ~10 px), so moving a
// point behind the camera never pays off.
constexpr double kBehindCost = 1e12;

struct System {
  Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
};

template <typename F>
void for_each_index(const std::vector<uint32_t>& indices, size_t n, F&& f) {
  if (indices.empty()) {
    for (size_t i = 0; i < n; ++i) f(i);
  } else {
    for (uint32_t i : indices) f(i);
  }
}

double cost(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
            const std::vector<uint32_t>& indices, const geometry::Intrinsics& K, const CameraFromWorld& pose) {
  double c = 0;
  for_each_index(indices, points.size(), [&](size_t i) {
    const Eigen::Vector3d p = pose.R * points[i] + pose.t;
    if (!(p.z() > kMinDepth)) {
      c += kBehindCost;
      return;
    }
    const double du = K.fx * p.x() / p.z() + K.cx - pixels[i].x();
    const double dv = K.fy * p.y() / p.z() + K.cy - pixels[i].y();
    c += du * du + dv * dv;
  });
  return c;
}

// Gauss-Newton normal equations in (w, dt) for R' = exp([w]x) R, t' = t + dt.
System linearise(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
                 const std::vector<uint32_t>& indices, const geometry::Intrinsics& K, const CameraFromWorld& pose) {
  System s;
  for_each_index(indices, points.size(), [&](size_t i) {
    const Eigen::Vector3d r = pose.R * points[i];
    const Eigen::Vector3d p = r + pose.t;
    if (!(p.z() > kMinDepth)) return;
    const double iz = 1.0 / p.z();
    const double du = K.fx * p.x() * iz + K.cx - pixels[i].x();
    const double dv = K.fy * p.y() * iz + K.cy - pixels[i].y();
    // d(u, v)/dp, then dp/dw = -[r]x and dp/dt = I.
    Eigen::Matrix<double, 2, 3> jp;
    jp << K.fx * iz, 0, -K.fx * p.x() * iz * iz, 0, K.fy * iz, -K.fy * p.y() * iz * iz;
    Eigen::Matrix3d rx;
    rx << 0, -r.z(), r.y(), r.z(), 0, -r.x(), -r.y(), r.x(), 0;
    Eigen::Matrix<double, 2, 6> j;
    j.leftCols<3>() = -jp * rx;
    j.rightCols<3>() = jp;
    const Eigen::Vector2d e(du, dv);
    s.H.noalias() += j.transpose() * j;
    s.g.noalias() += j.transpose() * e;
  });
  return s;
}

}  // namespace

Eigen::Matrix3d so3_exp(const Eigen::Vector3d& w) {
  const double th = w.norm();
  if (th < 1e-12) {
    Eigen::Matrix3d wx;
    wx << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
    return Eigen::Matrix3d::Identity() + wx;
  }
  return Eigen::AngleAxisd(th, w / th).toRotationMatrix();
}

RefineStats refine_pnp(const std::vector<Eigen::Vector2d>& pixels, const std::vector<Eigen::Vector3d>& points,
                       const std::vector<uint32_t>& indices, const geometry::Intrinsics& K, CameraFromWorld* pose,
                       const RefineOptions& options) {
  if (pixels.size() != points.size())
    fail(ErrorCode::InvalidArgument, "refine_pnp: " + std::to_string(pixels.size()) + " pixels but " +
                                         std::to_string(points.size()) + " points");
  for (uint32_t i : indices)
    if (i >= points.size()) fail(ErrorCode::InvalidArgument, "refine_pnp: index " + std::to_string(i) + " out of range");
  RefineStats stats;
  stats.points = uint32_t(indices.empty() ? points.size() : indices.size());
  stats.initial_cost = stats.final_cost = cost(pixels, points, indices, K, *pose);
  if (stats.points < 3) return stats;

  double lambda = 1e-3;
  double current = stats.initial_cost;
  System sys = linearise(pixels, points, indices, K, *pose);
  for (uint32_t it = 0; it < options.max_iterations; ++it) {
    ++stats.iterations;
    // Marquardt's scaling by the diagonal keeps the rotation and translation blocks comparable.
    Eigen::Matrix<double, 6, 6> A = sys.H;
    for (int k = 0; k < 6; ++k) A(k, k) += lambda * std::max(sys.H(k, k), 1e-12);
    const Eigen::Matrix<double, 6, 1> step = A.ldlt().solve(-sys.g);
    if (!step.allFinite()) break;
    CameraFromWorld next;
    next.R = so3_exp(step.head<3>()) * pose->R;
    next.t = pose->t + step.tail<3>();
    const double c = cost(pixels, points, indices, K, next);
    if (c < current) {
      const double gain = (current - c) / std::max(current, 1e-300);
      *pose = next;
      current = c;
      lambda = std::max(lambda * 0.1, 1e-12);
      if (gain < options.min_relative_decrease) break;
      sys = linearise(pixels, points, indices, K, *pose);
    } else {
      // At the optimum every step is rejected by rounding; the linear model tells when the
      // remaining possible gain is negligible, instead of ratcheting lambda up to its cap.
      const double predicted = -step.dot(sys.g) - 0.5 * step.dot(sys.H * step);
      if (predicted < options.min_relative_decrease * current) break;
      lambda *= 10;
      if (lambda > 1e12) break;
    }
  }
  stats.final_cost = current;
  return stats;
}

}  // namespace focustune::pose
