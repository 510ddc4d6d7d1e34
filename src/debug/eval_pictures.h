#pragma once
// `eval --debug-dir`: the pictures of a relocalization run.
//
// error_curves.svg: per error metric (rotation in degrees, translation in cm) the share of
// frames whose error is at most x; frames that failed to localize never count.
//
// queries/FRAME.png: the query image with a dot per feature cell, green where the head's scene
// coordinate reprojects within the RANSAC inlier threshold of the cell centre under the
// ground-truth pose, red elsewhere, and a label with the pose errors. Written for the first
// kFirstQueryPictures frames and every frame beyond 10cm/5deg, at most a cap per run.
#include <cstddef>
#include <string>
#include <vector>

#include "eval/metrics.h"
#include "debug/cell_reprojection.h"
#include "image/image.h"

namespace focustune::debug {

constexpr size_t kFirstQueryPictures = 5;

// Whether frame `index` gets a picture when `written` were written so far (`cap` at most).
bool wants_query_picture(size_t index, const eval::PoseError& error, size_t written, size_t cap);

// DIR/queries/frame-000012.png for "frame-000012.color.png".
std::string query_picture_path(const std::string& debug_dir, const std::string& frame_name);

// `img` and `K` as given to the localizer; `label` goes in the top left corner.
void write_query_picture(const std::string& path, const PredictedCells& cells, const image::RgbaImage& img,
                         const geometry::Intrinsics& K, const geometry::Pose& truth, double threshold_px,
                         const std::string& label);

void write_error_curves(const std::string& path, const std::vector<eval::PoseError>& errors);

}  // namespace focustune::debug
