#include "jobs/evaluate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/error.h"
#include "common/json_writer.h"
#include "common/process_memory.h"
#include "common/statistics.h"
#include "common/stopwatch.h"
#include "common/version.h"
#include "debug/debug_dir.h"
#include "debug/eval_pictures.h"
#include "eval/metrics.h"
#include "eval/segments.h"
#include "image/image.h"
#include "io/image_file.h"

namespace focustune::jobs {
namespace {

using Clock = SteadyClock;

std::string picture_label(const scene::Frame& frame, const localize::Localization& loc, const eval::PoseError& e) {
  char buf[160];
  if (!std::isfinite(e.rotation_deg))
    std::snprintf(buf, sizeof buf, "%s: no pose", frame.name.c_str());
  else
    std::snprintf(buf, sizeof buf, "%s: %.2f deg, %.1f cm, %u inliers", frame.name.c_str(), e.rotation_deg,
                  100 * e.translation_m, loc.inliers);
  return buf;
}

}  // namespace

EvaluationResult evaluate(gpu::Context& ctx, const localize::HeadSource& source, const scene::Dataset& dataset,
                          const EvaluateOptions& options) {
  if (dataset.frames.empty()) fail(ErrorCode::InvalidArgument, "eval: no frames in '" + dataset.root + "'");
  localize::LocalizerOptions lo;
  lo.height = options.height;
  lo.ransac = options.ransac;
  lo.top_clusters = options.top_clusters;
  localize::Localizer localizer(ctx, source, lo);

  const size_t total = options.limit ? std::min<size_t>(options.limit, dataset.frames.size()) : dataset.frames.size();
  EvaluationResult result;
  result.frames.reserve(total);
  const bool debug = !options.debug_dir.empty();
  if (debug) debug::make_directory(options.debug_dir + "/queries");
  size_t pictures = 0;
  for (size_t i = 0; i < total; ++i) {
    const scene::Frame& frame = dataset.frames[i];
    FrameResult fr;
    fr.record.name = frame.name;

    const auto t0 = Clock::now();
    const image::RgbaImage img = io::load_image(frame.image_path);
    fr.timings.load_ms = ms_since(t0);
    const geometry::Intrinsics K = frame.intrinsics(img.width, img.height);
    localize::Localization loc = localizer.localize(img, K);
    fr.timings.backbone_ms = loc.backbone_ms;
    fr.timings.head_ms = loc.head_ms;
    fr.timings.ransac_ms = loc.ransac_ms;
    fr.ransac = loc.ransac;
    fr.head = loc.head;
    fr.heads_run = uint32_t(loc.heads_run.size());

    // A pose with few inliers still counts with its real error, as in ACE's evaluation; only a
    // frame with no pose at all is a failure.
    const bool has_pose = loc.camera_to_world.allFinite();
    fr.record.camera_to_world = has_pose ? loc.camera_to_world : geometry::Pose::Identity();
    const eval::PoseError err = eval::pose_error(fr.record.camera_to_world, frame.camera_to_world);
    fr.record.rotation_error_deg = err.rotation_deg;
    fr.record.translation_error_m = err.translation_m;
    fr.record.inliers = loc.inliers;
    fr.error = has_pose ? err
                        : eval::PoseError{std::numeric_limits<double>::infinity(),
                                          std::numeric_limits<double>::infinity()};
    if (debug && debug::wants_query_picture(i, fr.error, pictures, options.debug_queries)) {
      const debug::PredictedCells cells{std::move(loc.scene_coordinates), loc.cells_x, loc.cells_y, loc.height,
                                        loc.intrinsics};
      debug::write_query_picture(debug::query_picture_path(options.debug_dir, frame.name), cells, img, K,
                                 frame.camera_to_world, localizer.ransac().threshold_px,
                                 picture_label(frame, loc, fr.error));
      ++pictures;
    }
    result.frames.push_back(fr);
    if (options.on_frame) options.on_frame(i, total, result.frames.back().record);
  }

  std::vector<eval::PoseError> errors;
  std::vector<std::string> names;
  std::vector<double> load, bb, hd, rs, query;
  double heads_run = 0;
  for (const FrameResult& f : result.frames) {
    query.push_back(f.timings.backbone_ms + f.timings.head_ms + f.timings.ransac_ms);
    heads_run += f.heads_run;
    errors.push_back(f.error);
    names.push_back(f.record.name);
    load.push_back(f.timings.load_ms);
    bb.push_back(f.timings.backbone_ms);
    hd.push_back(f.timings.head_ms);
    rs.push_back(f.timings.ransac_ms);
  }
  result.accuracy = eval::summarize(errors);
  result.segments = eval::segment_accuracy(names, errors, options.segment_frames);
  if (debug) debug::write_error_curves(options.debug_dir + "/error_curves.svg", errors);
  result.median = {median(load), median(bb), median(hd), median(rs)};
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / double(v.size());
  };
  result.mean = {mean(load), mean(bb), mean(hd), mean(rs)};
  result.peak_device_bytes = ctx.memory().stats().peak_reserved_bytes;
  result.heads = uint32_t(localizer.heads());
  result.mean_heads_run = result.frames.empty() ? 0 : heads_run / double(result.frames.size());
  result.median_query_ms = median(query);
  return result;
}

std::string metrics_json(const EvaluationResult& r) {
  const eval::Accuracy& a = r.accuracy;
  JsonObject j;
  j.text("focustune", version_string());
  j.integer("frames", a.frames);
  j.number("median_rotation_deg", a.median_rotation_deg, 6);
  j.number("median_translation_cm", a.median_translation_cm, 6);
  j.number("pct_10cm_5deg", a.pct_10cm_5deg, 6);
  j.number("pct_5cm_5deg", a.pct_5cm_5deg, 6);
  j.number("pct_2cm_2deg", a.pct_2cm_2deg, 6);
  j.number("pct_1cm_1deg", a.pct_1cm_1deg, 6);
  j.number("ms_load", r.median.load_ms, 6);
  j.number("ms_backbone", r.median.backbone_ms, 6);
  j.number("ms_head", r.median.head_ms, 6);
  j.number("ms_ransac", r.median.ransac_ms, 6);
  j.number("ms_query", r.median_query_ms, 6);
  j.integer("heads", r.heads);
  j.number("heads_run_mean", r.mean_heads_run, 6);
  j.integer("peak_device_bytes", r.peak_device_bytes);
  j.integer("peak_host_bytes", peak_host_bytes());
  std::vector<std::string> segments;
  for (const eval::SegmentAccuracy& sa : r.segments) {
    const eval::Accuracy& s = sa.accuracy;
    segments.push_back("{\"first\": " + json_string(sa.first) + ", \"last\": " + json_string(sa.last) +
                       ", \"frames\": " + std::to_string(s.frames) +
                       ", \"pct_10cm_5deg\": " + json_number(s.pct_10cm_5deg, 6) +
                       ", \"pct_5cm_5deg\": " + json_number(s.pct_5cm_5deg, 6) +
                       ", \"pct_2cm_2deg\": " + json_number(s.pct_2cm_2deg, 6) +
                       ", \"median_rotation_deg\": " + json_number(s.median_rotation_deg, 6) +
                       ", \"median_translation_cm\": " + json_number(s.median_translation_cm, 6) + "}");
  }
  j.json("segments", json_array(segments));
  if (const eval::SegmentAccuracy* w = eval::worst_segment(r.segments)) {
    j.text("worst_segment", w->first + " .. " + w->last);
    j.number("worst_segment_pct_10cm_5deg", w->accuracy.pct_10cm_5deg, 6);
    j.number("worst_segment_pct_5cm_5deg", w->accuracy.pct_5cm_5deg, 6);
  }
  return j.str();
}

}  // namespace focustune::jobs
