// RANSAC + P3P + iterative PnP (src/pose/ransac.h) on synthetic ACE-sized frames: 80x60 cells
// (4800 correspondences), 64 hypotheses, 60% outliers, 1 px noise. Host code, no reference: the
// time per frame is the number that matters (ACE's DSAC* runs at roughly this size per image).
// The CPU column is the whole process's CPU time, so on a loaded machine the all-threads case
// still shows what the parallel version costs in total (wall ~ CPU / threads when cores are free).
#include <Eigen/Geometry>
#include <cmath>
#include <thread>

#include "bench_common.h"
#include "common/random.h"
#include "pose/ransac.h"

namespace focustune::bench {
namespace {

const geometry::Intrinsics kK{585.0, 560.0, 331.7, 228.3};

double gaussian(CounterRng& r) {
  const double u = 1.0 - r.uniform(), v = r.uniform();
  return std::sqrt(-2 * std::log(u)) * std::cos(2 * M_PI * v);
}

pose::Correspondences make_frame(double outlier_share, uint64_t seed) {
  CounterRng r(seed);
  Eigen::Vector4d q(gaussian(r), gaussian(r), gaussian(r), gaussian(r));
  geometry::Pose c2w = geometry::Pose::Identity();
  c2w.topLeftCorner<3, 3>() = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
  c2w.topRightCorner<3, 1>() = Eigen::Vector3d(r.uniform(), r.uniform(), r.uniform()) * 10;
  const Eigen::Matrix3d Kinv = kK.matrix().inverse();
  pose::Correspondences c;
  for (int y = 0; y < 60; ++y)
    for (int x = 0; x < 80; ++x) {
      const Eigen::Vector2d px(8 * x + 4, 8 * y + 4);
      const Eigen::Vector2d src = r.uniform() >= outlier_share ? Eigen::Vector2d(px + Eigen::Vector2d(gaussian(r), gaussian(r)))
                                                               : Eigen::Vector2d(640 * r.uniform(), 480 * r.uniform());
      const Eigen::Vector3d cam = (1 + 4 * r.uniform()) * (Kinv * src.homogeneous());
      c.pixels.push_back(px);
      c.points.push_back((c2w * cam.homogeneous()).head<3>());
    }
  return c;
}

void ransac(benchmark::State& state, uint32_t threads) {
  // A few frames, cycled, so the time averages over sample draws rather than one lucky seed.
  static const std::vector<pose::Correspondences> frames = [] {
    std::vector<pose::Correspondences> f;
    for (uint64_t s = 0; s < 8; ++s) f.push_back(make_frame(0.6, 1000 + s));
    return f;
  }();
  pose::RansacOptions o;
  o.threads = threads;
  size_t k = 0;
  double inliers = 0, drawn = 0;
  for (auto _ : state) {
    geometry::Pose pose;
    pose::RansacStats st;
    const bool ok = pose::estimate_pose(frames[k++ % frames.size()], kK, o, &pose, &st);
    if (!ok) {
      state.SkipWithError(st.failure.c_str());
      break;
    }
    inliers += st.inliers;
    drawn += double(st.hypotheses_drawn);
    benchmark::DoNotOptimize(pose);
  }
  const double n = double(std::max<int64_t>(state.iterations(), 1));
  state.counters["inliers"] = inliers / n;
  state.counters["drawn"] = drawn / n;
  state.counters["threads"] = threads ? threads : std::max(1u, std::thread::hardware_concurrency());
}

BENCHMARK_CAPTURE(ransac, t1, 1u)->Name("ransac_4800_60pct_1thread/focustune")->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->MinTime(1.0);
BENCHMARK_CAPTURE(ransac, all, 0u)->Name("ransac_4800_60pct_allthreads/focustune")->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime()->MinTime(1.0);

}  // namespace
}  // namespace focustune::bench
