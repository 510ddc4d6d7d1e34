#pragma once
// Camera pose from 2D-3D correspondences (scene coordinates) by RANSAC, as DSAC* does in ACE's test
// script (docs/defaults.md#ransac): hypotheses from 4 random correspondences (P3P on 3, the 4th
// picks among its solutions, redrawn until all 4 reproject within the threshold), a soft inlier
// score, and iterative-PnP refinement of the best hypothesis only.
//
// PoseLib-style: options in (with a seed), stats out. Deterministic: hypothesis k draws from the
// counter-based stream (seed, k), is scored by one thread, and the winner is the highest score
// with ties to the lowest k, so the thread count never changes the result.
#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/camera.h"

namespace focustune::pose {

struct Correspondences {
  std::vector<Eigen::Vector2d> pixels;  // continuous pixel coordinates (camera.h)
  std::vector<Eigen::Vector3d> points;  // world coordinates; non-finite entries are skipped
};

struct RansacOptions {
  uint32_t hypotheses = 64;
  double threshold_px = 10;   // tau: inlier threshold and the sample-acceptance test
  double alpha = 100;         // score scale: alpha / (valid correspondences) * soft inlier count
  double max_error_px = 100;  // errors (and points behind the camera) are clamped to this
  // > 0 and below threshold_px (ours): after refining at threshold_px, refine again on the
  // correspondences within this many pixels, so a wide threshold's outliers leave the final least
  // squares (inliers are still counted at threshold_px). 0: DSAC*'s one refinement.
  double refine_threshold_px = 0;
  uint32_t refine_rounds = 100;
  uint32_t refine_iterations = 20;  // LM iterations per refinement round
  uint64_t seed = 2089;
  uint32_t threads = 0;  // 0: std::thread::hardware_concurrency()
  // Cap on samples over all hypotheses; each hypothesis may use max_tries / hypotheses of them
  // (a fixed share keeps the result independent of the thread count). Hypotheses that run out
  // are dropped; when all do, estimation fails.
  uint64_t max_tries = 1000000;
  // A refined pose with fewer inliers is returned but reported as a failure: with random
  // correspondences a hypothesis still gathers a handful of chance inliers.
  uint32_t min_inliers = 30;
};

struct RansacStats {
  bool success = false;
  std::string failure;             // why, when !success
  uint32_t valid = 0;              // correspondences with finite pixel and point
  uint32_t inliers = 0;            // of the final pose: reprojection error < threshold
  double score = 0;                // soft inlier score of the winning hypothesis (before refinement)
  double refined_score = 0;        // the same score for the final pose
  uint32_t winner = 0;             // index k of the winning hypothesis
  uint32_t hypotheses = 0;         // hypotheses that passed the 4-point test and were scored
  uint64_t hypotheses_drawn = 0;   // samples tried, redraws included
  uint32_t refine_rounds = 0;      // PnP refinements run on the winner
  uint32_t refine_iterations = 0;  // LM iterations over all those rounds
  double seconds = 0;              // wall time of estimate_pose
};

// Writes the camera-to-world pose when any hypothesis was found (also when success is false
// because of min_inliers). Returns stats->success. Error(InvalidArgument) for unusable options or
// intrinsics, or pixels and points of different lengths; data-dependent failures (fewer than 4
// valid correspondences, no hypothesis, too few inliers) only set success = false and failure.
bool estimate_pose(const Correspondences& corr, const geometry::Intrinsics& K, const RansacOptions& options,
                   geometry::Pose* camera_to_world, RansacStats* stats);

}  // namespace focustune::pose
