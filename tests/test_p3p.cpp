// P3P on bearing vectors (src/pose/p3p.h): exact random configurations must yield the true pose
// among the solutions; degenerate ones must yield nothing non-finite.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "common/random.h"
#include "pose/p3p.h"

namespace focustune::test {
namespace {

Eigen::Matrix3d random_rotation(CounterRng& r) {
  Eigen::Vector4d q;
  do {
    q = Eigen::Vector4d(r.uniform(), r.uniform(), r.uniform(), r.uniform()) * 2 - Eigen::Vector4d::Ones();
  } while (q.squaredNorm() > 1 || q.squaredNorm() < 1e-6);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const double c = std::clamp(((a * b.transpose()).trace() - 1) / 2, -1.0, 1.0);
  // acos loses half the digits near 1; the sine form is exact for tiny angles.
  const Eigen::Matrix3d d = a * b.transpose();
  const double s = Eigen::Vector3d(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1)).norm() / 2;
  return std::atan2(s, c) * 180 / M_PI;
}

// Three points in front of a random camera, within a 90 degree field of view, 1-5 m deep.
struct Config {
  pose::CameraFromWorld gt;
  std::array<Eigen::Vector3d, 3> bearings, points;
};

Config random_config(CounterRng& r) {
  Config c;
  c.gt.R = random_rotation(r);
  c.gt.t = Eigen::Vector3d(r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5) * 4;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d ray(2 * r.uniform() - 1, 2 * r.uniform() - 1, 1);
    const Eigen::Vector3d cam = ray * (1 + 4 * r.uniform());
    c.bearings[i] = ray.normalized();
    c.points[i] = c.gt.R.transpose() * (cam - c.gt.t);
  }
  return c;
}

TEST(P3P, RandomExactConfigurationsContainTheTruePose) {
  CounterRng r(11);
  const int trials = 20000;
  int found = 0, total_solutions = 0;
  double worst_rot = 0, worst_t = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const Config c = random_config(r);
    std::array<pose::CameraFromWorld, 4> sol;
    const int n = pose::solve_p3p(c.bearings, c.points, &sol);
    total_solutions += n;
    double best_rot = 1e9, best_t = 1e9;
    for (int s = 0; s < n; ++s) {
      ASSERT_TRUE(sol[s].R.allFinite() && sol[s].t.allFinite());
      // Every solution is a rotation that reproduces the three bearings with positive depth.
      EXPECT_LT((sol[s].R * sol[s].R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
      EXPECT_NEAR(sol[s].R.determinant(), 1.0, 1e-12);
      for (int i = 0; i < 3; ++i) {
        const Eigen::Vector3d p = sol[s].R * c.points[i] + sol[s].t;
        EXPECT_GT(p.z(), 0);
        EXPECT_LT((p.normalized() - c.bearings[i]).norm(), 1e-8);
      }
      const double er = rotation_error_deg(sol[s].R, c.gt.R);
      const double et = (sol[s].t - c.gt.t).norm() / std::max(c.gt.t.norm(), 1e-3);
      if (er + et < best_rot + best_t) best_rot = er, best_t = et;
    }
    if (best_rot < 1e-6 && best_t < 1e-8) {
      ++found;
      worst_rot = std::max(worst_rot, best_rot);
      worst_t = std::max(worst_t, best_t);
    } else {
      ADD_FAILURE() << "trial " << trial << ": " << n << " solutions, best rotation error " << best_rot
                    << " deg, relative translation error " << best_t;
    }
  }
  EXPECT_EQ(found, trials);
  RecordProperty("mean_solutions", std::to_string(double(total_solutions) / trials));
  std::printf("P3P: %d/%d found, %.3f solutions on average, worst %.2e deg / %.2e relative\n", found, trials,
              double(total_solutions) / trials, worst_rot, worst_t);
}

TEST(P3P, NearDegenerateConfigurationsStayFinite) {
  CounterRng r(12);
  int checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    Config c = random_config(r);
    const double eps = std::pow(10.0, -1.0 - 14.0 * r.uniform());  // 1e-1 .. 1e-15
    switch (trial % 5) {
      case 0:  // nearly collinear world points
        c.points[2] = c.points[0] + 0.7 * (c.points[1] - c.points[0]) + eps * Eigen::Vector3d(1, -2, 0.5);
        break;
      case 1:  // two nearly coincident world points
        c.points[1] = c.points[0] + eps * Eigen::Vector3d(0.3, 1, -1);
        break;
      case 2:  // nearly parallel bearings
        c.bearings[1] = (c.bearings[0] + eps * Eigen::Vector3d(1, 0.5, 0)).normalized();
        break;
      case 3:  // exactly coincident points and bearings
        c.points[2] = c.points[1];
        c.bearings[2] = c.bearings[1];
        break;
      case 4:  // a zero bearing
        c.bearings[0].setZero();
        break;
    }
    std::array<pose::CameraFromWorld, 4> sol;
    const int n = pose::solve_p3p(c.bearings, c.points, &sol);
    ASSERT_GE(n, 0);
    ASSERT_LE(n, 4);
    if (trial % 5 >= 3) {
      EXPECT_EQ(n, 0);
    }
    for (int s = 0; s < n; ++s) {
      ASSERT_TRUE(sol[s].R.allFinite()) << trial;
      ASSERT_TRUE(sol[s].t.allFinite()) << trial;
      EXPECT_NEAR(sol[s].R.determinant(), 1.0, 1e-9);
    }
    ++checked;
  }
  EXPECT_EQ(checked, 2000);
}

}  // namespace
}  // namespace focustune::test
