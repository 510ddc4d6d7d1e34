#include "pose/ransac.h"

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <system_error>
#include <thread>

#include "common/error.h"
#include "common/random.h"
#include "common/stopwatch.h"
#include "pose/p3p.h"
#include "pose/pnp_refine.h"

namespace focustune::pose {

namespace {

struct Frame {
  std::vector<Eigen::Vector2d> pixels;
  std::vector<Eigen::Vector3d> points;
  // The same, one array per coordinate: the scoring loop (64 hypotheses x every cell, most of
  // the run time) vectorises over them.
  std::vector<double> x, y, z, u, v;
  geometry::Intrinsics K;
};

// Reprojection error in pixels, clamped; behind the camera counts as the clamp value.
inline double reprojection_error(const Frame& f, const CameraFromWorld& pose, size_t i, double max_error) {
  const Eigen::Vector3d p = pose.R * f.points[i] + pose.t;
  if (!(p.z() > 0)) return max_error;
  const double du = f.K.fx * p.x() / p.z() + f.K.cx - f.pixels[i].x();
  const double dv = f.K.fy * p.y() / p.z() + f.K.cy - f.pixels[i].y();
  const double e = std::sqrt(du * du + dv * dv);
  return e < max_error ? e : max_error;  // also maps NaN (z denormal-small) to the clamp
}

// alpha / N * sum_i (1 - sigmoid(beta (e_i - tau))), beta = 5 / tau; 1 - sigmoid(z) = 1 / (1 + e^z).
// Written as Eigen array expressions over blocks so sqrt and exp vectorise (the scalar libm calls
// cannot); the summation order is fixed, so the score does not depend on the thread.
double soft_score(const Frame& f, const CameraFromWorld& pose, const RansacOptions& o) {
  constexpr int kBlock = 256;
  using Block = Eigen::Map<const Eigen::ArrayXd>;
  // Temporaries on the stack: heap-allocated ones cost more than the arithmetic.
  using Tmp = Eigen::Array<double, Eigen::Dynamic, 1, 0, kBlock, 1>;
  const double beta = 5.0 / o.threshold_px, tau = o.threshold_px;
  const double z_clamp = beta * (o.max_error_px - tau);
  const double max2 = o.max_error_px * o.max_error_px;
  const Eigen::Matrix3d& R = pose.R;
  const Eigen::Vector3d& t = pose.t;
  double sum = 0;
  const Eigen::Index n = Eigen::Index(f.x.size());
  for (Eigen::Index b = 0; b < n; b += kBlock) {
    const Eigen::Index m = std::min(Eigen::Index(kBlock), n - b);
    const Block X(f.x.data() + b, m), Y(f.y.data() + b, m), Z(f.z.data() + b, m), U(f.u.data() + b, m),
        V(f.v.data() + b, m);
    const Tmp pz = R(2, 0) * X + R(2, 1) * Y + R(2, 2) * Z + t[2];
    const Tmp iz = pz.inverse();
    const Tmp du = f.K.fx * (R(0, 0) * X + R(0, 1) * Y + R(0, 2) * Z + t[0]) * iz + (f.K.cx - U);
    const Tmp dv = f.K.fy * (R(1, 0) * X + R(1, 1) * Y + R(1, 2) * Z + t[1]) * iz + (f.K.cy - V);
    const Tmp e2 = du.square() + dv.square();
    // Behind the camera, beyond the clamp or NaN: the clamp value.
    const Tmp z = ((pz > 0) && (e2 < max2)).select(beta * (e2.sqrt() - tau), z_clamp);
    sum += (1.0 / (1.0 + z.exp())).sum();
  }
  return o.alpha / double(n) * sum;
}

struct Hypothesis {
  bool valid = false;
  CameraFromWorld pose;
  double score = -std::numeric_limits<double>::infinity();
  uint64_t tries = 0;
};

// Hypothesis k: samples from stream (seed, k) until one passes the 4-point test or the budget ends.
Hypothesis draw_hypothesis(const Frame& f, const RansacOptions& o, uint32_t k, uint64_t budget) {
  Hypothesis h;
  CounterRng rng(o.seed, k);
  const uint64_t n = f.points.size();
  const auto pick = [&] { return uint32_t(rng.next() % n); };
  std::array<CameraFromWorld, 4> solutions;
  while (h.tries < budget) {
    ++h.tries;
    uint32_t idx[4];
    for (int s = 0; s < 4; ++s) {
      bool fresh;
      do {
        idx[s] = pick();
        fresh = true;
        for (int r = 0; r < s; ++r) fresh &= idx[r] != idx[s];
      } while (!fresh);
    }
    std::array<Eigen::Vector3d, 3> bearings, points;
    for (int s = 0; s < 3; ++s) {
      const Eigen::Vector2d& px = f.pixels[idx[s]];
      bearings[s] = bearing(px.x(), px.y(), f.K.fx, f.K.fy, f.K.cx, f.K.cy);
      points[s] = f.points[idx[s]];
    }
    const int m = solve_p3p(bearings, points, &solutions);
    int best = -1;
    double best_error = std::numeric_limits<double>::infinity();
    for (int s = 0; s < m; ++s) {
      const double e = reprojection_error(f, solutions[s], idx[3], o.max_error_px);
      if (e < best_error) {
        best_error = e;
        best = s;
      }
    }
    if (best < 0 || !(best_error < o.threshold_px)) continue;
    bool all = true;
    for (int s = 0; s < 3 && all; ++s) all = reprojection_error(f, solutions[best], idx[s], o.max_error_px) < o.threshold_px;
    if (!all) continue;
    h.valid = true;
    h.pose = solutions[best];
    h.score = soft_score(f, h.pose, o);
    return h;
  }
  return h;
}

void check_options(const geometry::Intrinsics& K, const RansacOptions& o, const Correspondences& c) {
  const auto bad = [](const std::string& what) { fail(ErrorCode::InvalidArgument, "estimate_pose: " + what); };
  if (c.pixels.size() != c.points.size())
    bad(std::to_string(c.pixels.size()) + " pixels but " + std::to_string(c.points.size()) + " points");
  if (!(K.fx > 0) || !(K.fy > 0) || !std::isfinite(K.fx) || !std::isfinite(K.fy) || !std::isfinite(K.cx) ||
      !std::isfinite(K.cy))
    bad("intrinsics need finite fx, fy > 0 and a finite principal point");
  if (o.hypotheses == 0) bad("hypotheses must be at least 1");
  if (!(o.threshold_px > 0) || !std::isfinite(o.threshold_px)) bad("threshold_px must be finite and > 0");
  if (!(o.refine_threshold_px >= 0) || !std::isfinite(o.refine_threshold_px)) bad("refine_threshold_px must be finite and >= 0");
  if (!(o.max_error_px >= o.threshold_px) || !std::isfinite(o.max_error_px)) bad("max_error_px must be finite and >= threshold_px");
  if (!std::isfinite(o.alpha)) bad("alpha must be finite");
  if (o.max_tries < o.hypotheses) bad("max_tries must be at least the number of hypotheses");
}

constexpr size_t kMinTightInliers = 12;  // well above the 3 a pose needs, so LM is not underdetermined

}  // namespace

bool estimate_pose(const Correspondences& corr, const geometry::Intrinsics& K, const RansacOptions& o,
                   geometry::Pose* camera_to_world, RansacStats* stats_out) {
  const auto start = std::chrono::steady_clock::now();
  check_options(K, o, corr);
  RansacStats stats;
  const auto finish = [&](bool ok, std::string why) {
    stats.success = ok;
    stats.failure = std::move(why);
    stats.seconds = seconds_since(start);
    if (stats_out) *stats_out = stats;
    return ok;
  };

  Frame f;
  f.K = K;
  f.pixels.reserve(corr.points.size());
  f.points.reserve(corr.points.size());
  for (size_t i = 0; i < corr.points.size(); ++i) {
    if (!corr.pixels[i].allFinite() || !corr.points[i].allFinite()) continue;
    f.pixels.push_back(corr.pixels[i]);
    f.points.push_back(corr.points[i]);
    f.x.push_back(corr.points[i].x());
    f.y.push_back(corr.points[i].y());
    f.z.push_back(corr.points[i].z());
    f.u.push_back(corr.pixels[i].x());
    f.v.push_back(corr.pixels[i].y());
  }
  stats.valid = uint32_t(f.points.size());
  if (f.points.size() < 4)
    return finish(false, "only " + std::to_string(f.points.size()) + " valid correspondences (RANSAC needs 4)");

  // Dynamic assignment of k to threads is fine: each result lands in its own slot.
  const uint64_t budget = o.max_tries / o.hypotheses;
  std::vector<Hypothesis> hyps(o.hypotheses);
  std::atomic<uint32_t> next{0};
  const auto work = [&] {
    for (uint32_t k; (k = next.fetch_add(1)) < o.hypotheses;) hyps[k] = draw_hypothesis(f, o, k, budget);
  };
  uint32_t threads = o.threads ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = std::min(threads, o.hypotheses);
  if (threads <= 1) {
    work();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(threads - 1);
    // If the system refuses a thread, the ones running (and this one) take its share: the
    // dynamic assignment needs no fixed worker count.
    try {
      for (uint32_t t = 1; t < threads; ++t) pool.emplace_back(work);
    } catch (const std::system_error&) {
    }
    work();
    for (auto& th : pool) th.join();
  }

  int winner = -1;
  for (uint32_t k = 0; k < o.hypotheses; ++k) {
    stats.hypotheses_drawn += hyps[k].tries;
    if (!hyps[k].valid) continue;
    ++stats.hypotheses;
    if (winner < 0 || hyps[k].score > hyps[winner].score) winner = int(k);
  }
  if (winner < 0)
    return finish(false, "no hypothesis: no sample of 4 correspondences reprojected within " +
                             std::to_string(o.threshold_px) + " px in " + std::to_string(stats.hypotheses_drawn) +
                             " tries");
  stats.winner = uint32_t(winner);
  stats.score = hyps[winner].score;

  // DSAC*'s refinement: re-select inliers under the current pose and re-solve while the set grows.
  CameraFromWorld pose = hyps[winner].pose;
  RefineOptions ro;
  ro.max_iterations = o.refine_iterations;
  std::vector<uint32_t> inliers;
  const auto select = [&](double tau) {
    inliers.clear();
    for (size_t i = 0; i < f.points.size(); ++i)
      if (reprojection_error(f, pose, i, o.max_error_px) < tau) inliers.push_back(uint32_t(i));
  };
  const auto refine = [&](double tau) {
    size_t best = 0;
    select(tau);
    for (uint32_t round = 0; round < o.refine_rounds; ++round) {
      if (inliers.size() <= best) break;
      best = inliers.size();
      stats.refine_iterations += refine_pnp(f.pixels, f.points, inliers, K, &pose, ro).iterations;
      ++stats.refine_rounds;
      select(tau);
    }
  };
  refine(o.threshold_px);
  if (o.refine_threshold_px > 0 && o.refine_threshold_px < o.threshold_px) {
    // A wide threshold finds the pose; its least squares then carry residuals up to that wide,
    // which a second refinement on the tighter set no longer does. Too few tight inliers: the
    // first pose stays (select only rebuilds the set).
    select(o.refine_threshold_px);
    if (inliers.size() >= kMinTightInliers) refine(o.refine_threshold_px);
    select(o.threshold_px);  // inliers are always counted at threshold_px
  }
  stats.inliers = uint32_t(inliers.size());
  stats.refined_score = soft_score(f, pose, o);

  if (camera_to_world) {
    geometry::Pose c2w = geometry::Pose::Identity();
    c2w.topLeftCorner<3, 3>() = pose.R.transpose();
    c2w.topRightCorner<3, 1>() = -pose.R.transpose() * pose.t;
    *camera_to_world = c2w;
  }
  if (stats.inliers < o.min_inliers)
    return finish(false, "only " + std::to_string(stats.inliers) + " inliers after refinement (min_inliers " +
                             std::to_string(o.min_inliers) + ")");
  return finish(true, "");
}

}  // namespace focustune::pose
