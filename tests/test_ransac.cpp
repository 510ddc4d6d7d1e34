// Iterative PnP refinement and the DSAC*-style RANSAC (src/pose/) on synthetic frames with a
// known pose: 80x60 feature cells at pixels (8x + 4, 8y + 4), fx != fy, an off-centre principal
// point, scene depths 1-5 m, Gaussian pixel noise and a share of random outliers.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>

#include "common/error.h"
#include "common/random.h"
#include "pose/pnp_refine.h"
#include "pose/ransac.h"

namespace focustune::test {
namespace {

const geometry::Intrinsics kK{585.0, 560.0, 331.7, 228.3};

Eigen::Matrix3d random_rotation(CounterRng& r) {
  Eigen::Vector4d q;
  do {
    q = Eigen::Vector4d(r.uniform(), r.uniform(), r.uniform(), r.uniform()) * 2 - Eigen::Vector4d::Ones();
  } while (q.squaredNorm() > 1 || q.squaredNorm() < 1e-6);
  return Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
}

double gaussian(CounterRng& r) {
  const double u = 1.0 - r.uniform(), v = r.uniform();
  return std::sqrt(-2 * std::log(u)) * std::cos(2 * M_PI * v);
}

double rotation_error_deg(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  const Eigen::Matrix3d d = a * b.transpose();
  const double c = ((d.trace() - 1) / 2);
  const double s = Eigen::Vector3d(d(2, 1) - d(1, 2), d(0, 2) - d(2, 0), d(1, 0) - d(0, 1)).norm() / 2;
  return std::atan2(s, c) * 180 / M_PI;
}

struct Frame {
  pose::Correspondences corr;
  geometry::Pose c2w;
  std::vector<bool> inlier;
  uint32_t inliers = 0;
};

// Inlier cells: the 3D point lies on the ray through the noisy pixel, so its reprojection error
// is exactly the noise; outliers: a point on the ray of a uniformly random pixel.
Frame make_frame(double outlier_share, double noise_px, uint64_t seed, int width = 80, int height = 60) {
  CounterRng r(seed);
  Frame f;
  f.c2w = geometry::Pose::Identity();
  f.c2w.topLeftCorner<3, 3>() = random_rotation(r);
  f.c2w.topRightCorner<3, 1>() = Eigen::Vector3d(r.uniform() - 0.5, r.uniform() - 0.5, r.uniform() - 0.5) * 10;
  const Eigen::Matrix3d Kinv = kK.matrix().inverse();
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const Eigen::Vector2d px(8 * x + 4, 8 * y + 4);
      const bool in = r.uniform() >= outlier_share;
      Eigen::Vector2d source = px;
      if (in) {
        source += noise_px * Eigen::Vector2d(gaussian(r), gaussian(r));
      } else {
        source = Eigen::Vector2d(r.uniform() * 8 * width, r.uniform() * 8 * height);
      }
      const Eigen::Vector3d cam = (1 + 4 * r.uniform()) * (Kinv * source.homogeneous());
      f.corr.pixels.push_back(px);
      f.corr.points.push_back((f.c2w * cam.homogeneous()).head<3>());
      f.inlier.push_back(in);
      f.inliers += in;
    }
  return f;
}

pose::CameraFromWorld world_to_camera(const geometry::Pose& c2w) {
  pose::CameraFromWorld p;
  p.R = c2w.topLeftCorner<3, 3>().transpose();
  p.t = -p.R * c2w.topRightCorner<3, 1>();
  return p;
}

double sum_squared_error(const Frame& f, const std::vector<uint32_t>& idx, const pose::CameraFromWorld& p) {
  double c = 0;
  for (uint32_t i : idx) {
    const Eigen::Vector3d q = p.R * f.corr.points[i] + p.t;
    const Eigen::Vector2d u(kK.fx * q.x() / q.z() + kK.cx, kK.fy * q.y() / q.z() + kK.cy);
    c += (u - f.corr.pixels[i]).squaredNorm();
  }
  return c;
}

std::vector<uint32_t> inlier_indices(const Frame& f) {
  std::vector<uint32_t> idx;
  for (uint32_t i = 0; i < f.inlier.size(); ++i)
    if (f.inlier[i]) idx.push_back(i);
  return idx;
}

pose::CameraFromWorld perturb(const pose::CameraFromWorld& p, double deg, double metres, CounterRng& r) {
  const Eigen::Vector3d axis = Eigen::Vector3d(gaussian(r), gaussian(r), gaussian(r)).normalized();
  const Eigen::Vector3d dir = Eigen::Vector3d(gaussian(r), gaussian(r), gaussian(r)).normalized();
  pose::CameraFromWorld q;
  q.R = Eigen::AngleAxisd(deg * M_PI / 180, axis).toRotationMatrix() * p.R;
  q.t = p.t + metres * dir;
  return q;
}

TEST(PnPRefine, ConvergesToTheTruthOnNoiselessData) {
  CounterRng r(5);
  for (int trial = 0; trial < 10; ++trial) {
    const Frame f = make_frame(0.0, 0.0, 100 + trial, 20, 15);
    const pose::CameraFromWorld gt = world_to_camera(f.c2w);
    pose::CameraFromWorld p = perturb(gt, 3.0, 0.1, r);
    const auto st = pose::refine_pnp(f.corr.pixels, f.corr.points, {}, kK, &p);
    EXPECT_EQ(st.points, 300u);
    EXPECT_LT(rotation_error_deg(p.R, gt.R), 1e-7);
    EXPECT_LT((p.t - gt.t).norm(), 1e-9);
    EXPECT_LT(st.final_cost, 1e-14);
    EXPECT_GT(st.initial_cost, 1e3);
    EXPECT_LT((p.R * p.R.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
}

TEST(PnPRefine, ReachesTheLeastSquaresOptimumOnNoisyData) {
  CounterRng r(6);
  for (int trial = 0; trial < 10; ++trial) {
    const Frame f = make_frame(0.5, 1.0, 200 + trial, 40, 30);
    const std::vector<uint32_t> idx = inlier_indices(f);
    const pose::CameraFromWorld gt = world_to_camera(f.c2w);
    pose::CameraFromWorld p = perturb(gt, 1.0, 0.05, r);
    const auto st = pose::refine_pnp(f.corr.pixels, f.corr.points, idx, kK, &p);
    // The optimum is at least as good as the true pose, and not far from it (1 px noise).
    const double at_truth = sum_squared_error(f, idx, gt);
    EXPECT_LT(st.final_cost, st.initial_cost);
    EXPECT_LE(st.final_cost, at_truth * (1 + 1e-9));
    // Fitting 6 parameters to ~600 noisy points removes only ~6 of ~1200 squared-error units.
    EXPECT_GT(st.final_cost, 0.95 * at_truth);
    EXPECT_NEAR(st.final_cost, sum_squared_error(f, idx, p), 1e-6 * st.final_cost);
    EXPECT_LT(rotation_error_deg(p.R, gt.R), 0.1);
    EXPECT_LT((p.R.transpose() * p.t - gt.R.transpose() * gt.t).norm(), 0.02);
    // Converged: a second run does not improve it.
    pose::CameraFromWorld again = p;
    const auto st2 = pose::refine_pnp(f.corr.pixels, f.corr.points, idx, kK, &again);
    EXPECT_GE(st2.final_cost, st.final_cost * (1 - 1e-9));
  }
}

TEST(PnPRefine, RejectsMismatchedInput) {
  pose::CameraFromWorld p;
  EXPECT_THROW(pose::refine_pnp({Eigen::Vector2d(1, 2)}, {}, {}, kK, &p), Error);
  EXPECT_THROW(pose::refine_pnp({Eigen::Vector2d(1, 2)}, {Eigen::Vector3d(0, 0, 1)}, {3}, kK, &p), Error);
}

struct PoseError {
  double metres, degrees;
};

PoseError pose_error(const geometry::Pose& est, const geometry::Pose& gt) {
  return {(est.topRightCorner<3, 1>() - gt.topRightCorner<3, 1>()).norm(),
          rotation_error_deg(est.topLeftCorner<3, 3>(), gt.topLeftCorner<3, 3>())};
}

struct Case {
  double outliers, noise;
  uint64_t seed;
};

class RansacSynthetic : public ::testing::TestWithParam<Case> {};

TEST_P(RansacSynthetic, RecoversThePose) {
  const Case c = GetParam();
  const Frame f = make_frame(c.outliers, c.noise, c.seed);
  pose::RansacOptions o;
  geometry::Pose est;
  pose::RansacStats st;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, o, &est, &st)) << st.failure;
  const PoseError e = pose_error(est, f.c2w);
  // With ~900-2400 inliers the least-squares pose is within about a millimetre (measured up to
  // 0.6 mm / 0.013 deg at 1 px, 80% outliers); the bound scales with the noise and keeps a 5x
  // margin: 3 mm and 0.06 deg per pixel of noise sigma, well inside 1 cm / 0.5 deg.
  const double tol_m = 0.003 * c.noise, tol_deg = 0.06 * c.noise;
  EXPECT_LT(e.metres, tol_m);
  EXPECT_LT(e.degrees, tol_deg);
  // All true inliers (noise << 10 px) plus the odd outlier that lands within 10 px by chance
  // (pi * 10^2 / (640 * 480) ~ 0.1% of the outliers).
  EXPECT_GE(st.inliers, uint32_t(0.998 * f.inliers));
  EXPECT_LE(st.inliers, f.inliers + uint32_t(0.003 * (4800 - f.inliers)) + 2);
  EXPECT_EQ(st.valid, 4800u);
  EXPECT_EQ(st.hypotheses, 64u);
  EXPECT_GE(st.hypotheses_drawn, 64u);
  EXPECT_GE(st.refine_rounds, 1u);
  EXPECT_GT(st.refined_score, 0);
  EXPECT_LE(st.refined_score, o.alpha);
  EXPECT_TRUE(st.failure.empty());
  std::printf("outliers %.0f%% noise %.1f px: %.2f mm %.4f deg, inliers %u (true %u), drawn %llu, rounds %u (%u LM), "
              "score %.2f -> %.2f, %.1f ms\n",
              100 * c.outliers, c.noise, 1e3 * e.metres, e.degrees, st.inliers, f.inliers,
              (unsigned long long)st.hypotheses_drawn, st.refine_rounds, st.refine_iterations, st.score, st.refined_score, 1e3 * st.seconds);
}

INSTANTIATE_TEST_SUITE_P(Outliers, RansacSynthetic,
                         ::testing::Values(Case{0.5, 0.5, 1}, Case{0.5, 1.0, 2}, Case{0.7, 0.5, 3}, Case{0.7, 1.0, 4},
                                           Case{0.8, 0.5, 5}, Case{0.8, 1.0, 6}));

// A wide threshold with a second, tight refinement (refine_threshold_px): the wide first pass
// admits chance outliers within 30 px into the least squares (the pose is then off by about a
// millimetre); refined again on those within 10 px it is as tight as DSAC*'s one pass at 10 px.
TEST(Ransac, ASecondTightRefinementDropsTheWideThresholdsOutliers) {
  const Frame f = make_frame(0.7, 0.5, 3);
  pose::RansacOptions wide;
  wide.hypotheses = 256;
  wide.threshold_px = 30;
  pose::RansacOptions tight = wide;
  tight.refine_threshold_px = 10;
  pose::RansacOptions dsac;  // 64 hypotheses, 10 px
  geometry::Pose pw, pt, pd;
  pose::RansacStats sw, st, sd;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, wide, &pw, &sw)) << sw.failure;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, tight, &pt, &st)) << st.failure;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, dsac, &pd, &sd)) << sd.failure;
  const PoseError ew = pose_error(pw, f.c2w), et = pose_error(pt, f.c2w), ed = pose_error(pd, f.c2w);
  std::printf("30 px: %.3f mm %.4f deg; 30 then 10 px: %.3f mm %.4f deg; 10 px: %.3f mm %.4f deg\n", 1e3 * ew.metres,
              ew.degrees, 1e3 * et.metres, et.degrees, 1e3 * ed.metres, ed.degrees);
  EXPECT_LT(et.metres, 0.003 * 0.5);  // RecoversThePose's bound at this noise
  EXPECT_LT(et.degrees, 0.06 * 0.5);
  EXPECT_LT(et.metres, 0.5 * ew.metres) << "the second refinement must tighten the wide pose";
  EXPECT_EQ(st.winner, sw.winner) << "the same hypothesis wins; only the refinement differs";
  EXPECT_GT(st.refine_rounds, sw.refine_rounds);
  // Inliers are counted at threshold_px either way: all true ones plus chance ones within 30 px.
  EXPECT_GE(st.inliers, uint32_t(0.998 * f.inliers));
  EXPECT_LE(st.inliers, f.inliers + uint32_t(0.02 * (4800 - f.inliers)) + 2);

  // Too few correspondences within the tight threshold (noise 15 px, 1 px): the wide pose stays.
  const Frame noisy = make_frame(0.3, 15.0, 4);
  pose::RansacOptions loose = wide, hair = wide;
  hair.refine_threshold_px = 1;
  geometry::Pose pl, ph;
  pose::RansacStats sl, sh;
  ASSERT_TRUE(pose::estimate_pose(noisy.corr, kK, loose, &pl, &sl)) << sl.failure;
  ASSERT_TRUE(pose::estimate_pose(noisy.corr, kK, hair, &ph, &sh)) << sh.failure;
  EXPECT_EQ(ph, pl);
  EXPECT_EQ(sh.inliers, sl.inliers);

  pose::RansacOptions bad = wide;
  bad.refine_threshold_px = -1;
  geometry::Pose p;
  pose::RansacStats s;
  EXPECT_THROW(pose::estimate_pose(f.corr, kK, bad, &p, &s), Error);
}

bool same_result(const geometry::Pose& a, const pose::RansacStats& sa, const geometry::Pose& b,
                 const pose::RansacStats& sb) {
  return a == b && sa.inliers == sb.inliers && sa.score == sb.score && sa.refined_score == sb.refined_score &&
         sa.winner == sb.winner && sa.hypotheses_drawn == sb.hypotheses_drawn && sa.refine_rounds == sb.refine_rounds;
}

TEST(Ransac, DeterministicWhateverTheThreadCount) {
  const Frame f = make_frame(0.7, 1.0, 7);
  pose::RansacOptions o;
  geometry::Pose p1, p4, p4b, pother;
  pose::RansacStats s1, s4, s4b, sother;
  o.threads = 1;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, o, &p1, &s1));
  o.threads = 4;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, o, &p4, &s4));
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, o, &p4b, &s4b));
  EXPECT_TRUE(same_result(p1, s1, p4, s4));
  EXPECT_TRUE(same_result(p4, s4, p4b, s4b));
  for (uint32_t threads : {0u, 3u, 64u, 100u}) {
    geometry::Pose p;
    pose::RansacStats s;
    o.threads = threads;
    ASSERT_TRUE(pose::estimate_pose(f.corr, kK, o, &p, &s));
    EXPECT_TRUE(same_result(p1, s1, p, s)) << threads << " threads";
  }
  // Another seed draws other samples: another winning hypothesis, the same pose within noise.
  o.seed = 2090;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, o, &pother, &sother));
  EXPECT_NE(s4.score, sother.score);
  EXPECT_NE(s4.hypotheses_drawn, sother.hypotheses_drawn);
  EXPECT_LT(pose_error(pother, f.c2w).metres, 0.01);
  EXPECT_LT(pose_error(pother, p4).metres, 0.005);
}

TEST(Ransac, ScoreIsTheClampedSoftInlierCount) {
  Frame f = make_frame(0.6, 1.0, 11);
  // Some outliers behind the camera: they must count as the clamp (100 px), not project.
  uint32_t behind = 0;
  const Eigen::Vector3d centre = f.c2w.topRightCorner<3, 1>();
  for (size_t i = 0; i < f.corr.points.size() && behind < 300; ++i)
    if (!f.inlier[i]) {
      f.corr.points[i] = centre - (f.corr.points[i] - centre);
      ++behind;
    }
  geometry::Pose est;
  pose::RansacStats st;
  pose::RansacOptions o;
  o.threshold_px = 8;  // away from the defaults, so the formula's tau and beta are exercised
  o.alpha = 50;
  o.max_error_px = 60;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, o, &est, &st)) << st.failure;
  const pose::CameraFromWorld p = world_to_camera(est);
  double sum = 0;
  uint32_t inliers = 0, seen_behind = 0;
  for (size_t i = 0; i < f.corr.points.size(); ++i) {
    const Eigen::Vector3d q = p.R * f.corr.points[i] + p.t;
    double e = o.max_error_px;
    if (q.z() > 0) {
      e = std::min(e, (Eigen::Vector2d(kK.fx * q.x() / q.z() + kK.cx, kK.fy * q.y() / q.z() + kK.cy) - f.corr.pixels[i]).norm());
    } else {
      ++seen_behind;
    }
    const double beta = 5 / o.threshold_px;
    sum += 1 - 1 / (1 + std::exp(-beta * (e - o.threshold_px)));
    inliers += e < o.threshold_px;
  }
  EXPECT_EQ(seen_behind, behind);
  EXPECT_NEAR(st.refined_score, o.alpha / 4800 * sum, 1e-9 * st.refined_score);
  EXPECT_EQ(st.inliers, inliers);
  EXPECT_LT(pose_error(est, f.c2w).metres, 0.003);
}

TEST(Ransac, SkipsNonFiniteCorrespondences) {
  Frame f = make_frame(0.5, 0.5, 8);
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  uint32_t bad = 0;
  for (size_t i = 0; i < f.corr.points.size(); i += 3, ++bad) {
    if (i % 2) {
      f.corr.points[i].y() = nan;
    } else {
      f.corr.pixels[i].x() = inf;
    }
    if (f.inlier[i]) --f.inliers;
  }
  geometry::Pose est;
  pose::RansacStats st;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, {}, &est, &st)) << st.failure;
  EXPECT_EQ(st.valid, 4800u - bad);
  EXPECT_LT(pose_error(est, f.c2w).metres, 0.005);
  EXPECT_GE(st.inliers, uint32_t(0.998 * f.inliers));
  EXPECT_LE(st.inliers, f.inliers + 10);
}

TEST(Ransac, FailsCleanly) {
  geometry::Pose est = geometry::Pose::Identity();
  pose::RansacStats st;
  const Frame f = make_frame(0.0, 0.0, 9, 2, 2);  // exactly 4 correspondences: solvable
  pose::RansacOptions four;
  four.hypotheses = 4;
  four.min_inliers = 4;
  ASSERT_TRUE(pose::estimate_pose(f.corr, kK, four, &est, &st)) << st.failure;
  EXPECT_LT(pose_error(est, f.c2w).metres, 1e-6);

  pose::Correspondences three{{f.corr.pixels.begin(), f.corr.pixels.begin() + 3},
                              {f.corr.points.begin(), f.corr.points.begin() + 3}};
  est = geometry::Pose::Identity();
  EXPECT_FALSE(pose::estimate_pose(three, kK, {}, &est, &st));
  EXPECT_FALSE(st.success);
  EXPECT_NE(st.failure.find("only 3 valid"), std::string::npos) << st.failure;
  EXPECT_EQ(est, geometry::Pose::Identity());

  pose::Correspondences none;
  EXPECT_FALSE(pose::estimate_pose(none, kK, {}, &est, &st));
  EXPECT_NE(st.failure.find("only 0 valid"), std::string::npos);

  pose::Correspondences nans = f.corr;
  for (auto& p : nans.points) p.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(pose::estimate_pose(nans, kK, {}, &est, &st));
  EXPECT_EQ(st.valid, 0u);

  // All outliers: chance hypotheses exist but gather only a handful of inliers.
  const Frame junk = make_frame(1.0, 0.0, 10);
  EXPECT_FALSE(pose::estimate_pose(junk.corr, kK, {}, &est, &st));
  EXPECT_FALSE(st.success);
  EXPECT_FALSE(st.failure.empty());
  std::printf("all outliers: %s (inliers %u, hypotheses %u, drawn %llu, %.1f ms)\n", st.failure.c_str(), st.inliers,
              st.hypotheses, (unsigned long long)st.hypotheses_drawn, 1e3 * st.seconds);

  // With too small a budget of samples no hypothesis passes at all.
  pose::RansacOptions tiny;
  tiny.max_tries = 64;
  EXPECT_FALSE(pose::estimate_pose(junk.corr, kK, tiny, &est, &st));
  EXPECT_EQ(st.hypotheses_drawn, 64u);
  EXPECT_NE(st.failure.find("no hypothesis"), std::string::npos) << st.failure;

  // Unusable arguments are programming errors.
  pose::Correspondences mismatched = f.corr;
  mismatched.points.pop_back();
  EXPECT_THROW(pose::estimate_pose(mismatched, kK, {}, &est, &st), Error);
  EXPECT_THROW(pose::estimate_pose(f.corr, geometry::Intrinsics{0, 500, 320, 240}, {}, &est, &st), Error);
  pose::RansacOptions bad;
  bad.hypotheses = 0;
  EXPECT_THROW(pose::estimate_pose(f.corr, kK, bad, &est, &st), Error);
  bad = {};
  bad.threshold_px = -1;
  EXPECT_THROW(pose::estimate_pose(f.corr, kK, bad, &est, &st), Error);
}

}  // namespace
}  // namespace focustune::test
