#pragma once
// Relocalization of a query split with trained heads (`focustune eval`, docs/defaults.md#metrics):
// every frame through the Localizer (localize/localizer.h), then ACE's accuracy metrics against the
// split's ground truth.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "eval/metrics.h"
#include "eval/segments.h"
#include "gpu/context.h"
#include "scene/dataset.h"
#include "io/pose_file.h"
#include "localize/localizer.h"
#include "pose/ransac.h"

namespace focustune::jobs {

struct EvaluateOptions {
  uint32_t height = 0;    // rows of the resized query image; 0: the source's (ACE's image_height 480)
  uint32_t limit = 0;     // first N frames (sorted by name); 0: all
  // Segments reported beside the averages (eval/segments.h): blocks of this many frames; 0: each
  // run of consecutive frame numbers (and each sequence folder).
  uint32_t segment_frames = 0;
  pose::RansacOptions ransac = localize::ransac_from_the_map();  // LocalizerOptions::ransac
  uint32_t top_clusters = localize::kDefaultTopClusters;  // LocalizerOptions::top_clusters
  // Called after each frame with its 0-based index and the total, for progress output.
  std::function<void(size_t index, size_t total, const io::PoseRecord& record)> on_frame;
  // Non-empty: pictures for a person go into this folder (--debug-dir, debug/eval_pictures.h):
  // error_curves.svg, and queries/*.png for the first frames and the failed ones, at most
  // debug_queries of those.
  std::string debug_dir;
  uint32_t debug_queries = 20;
};

struct FrameTimings {
  double load_ms = 0;      // decoding the image file
  double backbone_ms = 0;  // warp and backbone (Localization::backbone_ms)
  double head_ms = 0;      // every head, the download and dehomogenisation
  double ransac_ms = 0;    // over every head
};

struct FrameResult {
  io::PoseRecord record;  // estimate (identity when no hypothesis was found), errors, inliers
  eval::PoseError error;  // infinite when localization failed
  pose::RansacStats ransac;  // of the chosen head
  uint32_t head = 0;         // the chosen head (of an ensemble)
  uint32_t heads_run = 0;    // of the map's heads (the cluster selection's)
  FrameTimings timings;
};

struct EvaluationResult {
  std::vector<FrameResult> frames;
  eval::Accuracy accuracy;
  std::vector<eval::SegmentAccuracy> segments;
  FrameTimings median;  // per-stage medians over the frames
  FrameTimings mean;
  uint64_t peak_device_bytes = 0;  // device memory reserved at the peak of the context's life
  uint32_t heads = 0;              // the source's
  double mean_heads_run = 0;       // per frame
  double median_query_ms = 0;      // per frame: backbone + heads + RANSAC (no image decode)
};

// Error(InvalidArgument) as the Localizer reports it, or when the dataset has no frames; image and
// weight errors as their loaders report them.
EvaluationResult evaluate(gpu::Context& ctx, const localize::HeadSource& source, const scene::Dataset& dataset,
                          const EvaluateOptions& options);

// The metrics as a JSON object (frames, median_rotation_deg, median_translation_cm, pct_*,
// ms_* medians per frame (ms_query: backbone, heads and RANSAC together), heads and
// heads_run_mean (the cluster selection), peak_device_bytes and the process's peak_host_bytes, then `segments`,
// each with its first and last frame and metrics, and the worst segment's pct_10cm_5deg and
// pct_5cm_5deg as worst_segment_*).
std::string metrics_json(const EvaluationResult& result);

}  // namespace focustune::jobs
