#pragma once
// Relocalization of a query split with a trained head (`focustune eval`, DESIGN.md section 2):
// per frame, image -> backbone features -> head scene coordinates -> RANSAC pose, then ACE's
// accuracy metrics against the split's ground truth. The head comes as a HeadSource, whatever
// file it was read from (ACE's head.pt today, a focustune map later).
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "backbone/backbone.h"
#include "eval/metrics.h"
#include "gpu/context.h"
#include "head/head_spec.h"
#include "image/preprocess.h"
#include "io/dataset.h"
#include "io/pose_file.h"
#include "pose/ransac.h"

namespace focustune::localize {

// Everything that fixes what a head expects as input.
struct HeadSource {
  head::HeadParams head;
  backbone::BackboneOptions backbone;
  // Grayscale conversion the head was trained with; unset: the backbone's own. ACE's XFeat
  // reference head needs Luma (its loader's grayscale); offset and scale stay the backbone's.
  std::optional<image::GrayMode> gray;
  // The backbone weights' hash the head was trained with (a map records it); a mismatch is an
  // error, because a head is meaningless on other features. Unset for ACE's head files.
  std::optional<uint64_t> backbone_hash;
};

struct EvaluateOptions {
  uint32_t height = 480;  // rows of the resized query image (ACE's image_height)
  uint32_t limit = 0;     // first N frames (sorted by name); 0: all
  pose::RansacOptions ransac;
  // Called after each frame with its 0-based index and the total, for progress output.
  std::function<void(size_t index, size_t total, const io::PoseRecord& record)> on_frame;
};

struct FrameTimings {
  double load_ms = 0;      // decoding the image file
  double backbone_ms = 0;  // upload, warp and backbone, submitted and waited for
  double head_ms = 0;      // head forward, download and dehomogenisation
  double ransac_ms = 0;
};

struct FrameResult {
  io::PoseRecord record;  // estimate (identity when no hypothesis was found), errors, inliers
  eval::PoseError error;  // infinite when localization failed
  pose::RansacStats ransac;
  FrameTimings timings;
};

struct EvaluationResult {
  std::vector<FrameResult> frames;
  eval::Accuracy accuracy;
  FrameTimings median;  // per-stage medians over the frames
  FrameTimings mean;
};

// Error(InvalidArgument) when the head's input channels differ from the backbone's, or the
// dataset has no frames; image and weight errors as their loaders report them.
EvaluationResult evaluate(gpu::Context& ctx, const HeadSource& source, const io::Dataset& dataset,
                          const EvaluateOptions& options);

// The metrics as a JSON object (frames, median_rotation_deg, median_translation_cm, pct_*,
// ms_* medians per frame).
std::string metrics_json(const EvaluationResult& result);

}  // namespace focustune::localize
