#include "localize/evaluate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include "common/error.h"
#include "common/json_writer.h"
#include "eval/metrics.h"
#include "image/image.h"
#include "localize/head_inference.h"

namespace focustune::localize {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

}  // namespace

EvaluationResult evaluate(gpu::Context& ctx, const HeadSource& source, const io::Dataset& dataset,
                          const EvaluateOptions& options) {
  if (dataset.frames.empty()) fail(ErrorCode::InvalidArgument, "eval: no frames in '" + dataset.root + "'");
  if (options.height == 0) fail(ErrorCode::InvalidArgument, "eval: image height must be positive");
  auto net = backbone::create_backbone(ctx, source.backbone);
  if (source.backbone_hash && *source.backbone_hash != net->weights_hash())
    fail(ErrorCode::InvalidArgument, "eval: the map was made with other " + source.backbone.name +
                                         " weights than " + source.backbone.weights + " (weights hash differs)");
  if (net->channels() != source.head.spec.in_channels)
    fail(ErrorCode::InvalidArgument, "eval: the head takes " + std::to_string(source.head.spec.in_channels) +
                                         "-d input but backbone " + net->name() + " gives " +
                                         std::to_string(net->channels()));
  image::GrayConversion gray = net->gray_conversion();
  if (source.gray) gray.mode = *source.gray;
  HeadInference head(ctx, source.head);

  const size_t total = options.limit ? std::min<size_t>(options.limit, dataset.frames.size()) : dataset.frames.size();
  EvaluationResult result;
  result.frames.reserve(total);
  gpu::Buffer gray_buf, mask_buf, features;
  VkDeviceSize gray_bytes = 0, feature_bytes = 0;
  for (size_t i = 0; i < total; ++i) {
    const io::Frame& frame = dataset.frames[i];
    FrameResult fr;
    fr.record.name = frame.name;

    auto t0 = Clock::now();
    const image::RgbaImage img = image::load_image(frame.image_path);
    fr.timings.load_ms = ms_since(t0);

    t0 = Clock::now();
    const image::WarpPlan plan = image::plan_warp(img.width, img.height, frame.intrinsics(img.width, img.height),
                                                  options.height, image::Augmentation{});
    if (plan.width == 0 || plan.height == 0)
      fail(ErrorCode::InvalidArgument, "eval: " + frame.image_path + " resized to height " +
                                           std::to_string(options.height) + " is empty");
    const VkDeviceSize pixels = VkDeviceSize(plan.width) * plan.height;
    if (pixels * 4 > gray_bytes) {
      gray_bytes = pixels * 4;
      gray_buf = ctx.create_buffer(gray_bytes, "eval gray");
      mask_buf = ctx.create_buffer(gray_bytes, "eval mask");
    }
    const backbone::FeatureSize fs = net->feature_size(plan.height, plan.width);
    const uint32_t cells = fs.height * fs.width;
    const VkDeviceSize fbytes = VkDeviceSize(net->channels()) * cells * nn::dtype_bytes(net->feature_dtype());
    if (fbytes > feature_bytes) {
      feature_bytes = fbytes;
      features = ctx.create_buffer(feature_bytes, "eval features");
    }
    const gpu::Buffer rgba = image::upload_image(ctx, img);
    {
      gpu::Stream s(ctx);
      image::warp_to_gray(s, rgba, plan, gray, img.mean_gray, {&gray_buf, 0, pixels * 4}, {&mask_buf, 0, pixels * 4});
      net->forward(s, {&gray_buf, 0, pixels * 4}, plan.height, plan.width, {&features, 0, fbytes});
      s.submit();
    }
    fr.timings.backbone_ms = ms_since(t0);

    t0 = Clock::now();
    {
      gpu::Stream s(ctx);
      head.forward(s, {&features, 0, fbytes}, net->feature_dtype(), cells);
      s.submit();
    }
    const std::vector<double> scene = head.download_scene_coordinates();
    fr.timings.head_ms = ms_since(t0);

    // Cell (x, y) covers pixels [8x, 8x + 8) x [8y, 8y + 8) of the resized image, so its centre
    // is at (8x + 4, 8y + 4) in continuous coordinates, as ACE's RANSAC uses it.
    pose::Correspondences corr;
    corr.pixels.resize(cells);
    corr.points.resize(cells);
    for (uint32_t y = 0; y < fs.height; ++y)
      for (uint32_t x = 0; x < fs.width; ++x) {
        const size_t c = size_t(y) * fs.width + x;
        corr.pixels[c] = {8.0 * x + 4.0, 8.0 * y + 4.0};
        corr.points[c] = {scene[c * 3], scene[c * 3 + 1], scene[c * 3 + 2]};
      }

    t0 = Clock::now();
    geometry::Pose estimate = geometry::Pose::Constant(std::numeric_limits<double>::quiet_NaN());
    pose::estimate_pose(corr, plan.intrinsics, options.ransac, &estimate, &fr.ransac);
    fr.timings.ransac_ms = ms_since(t0);

    // A pose with few inliers still counts with its real error, as in ACE's evaluation; only a
    // frame with no pose at all is a failure.
    const geometry::Pose truth = plan.warp_pose(frame.camera_to_world);
    const bool has_pose = estimate.allFinite();
    fr.record.camera_to_world = has_pose ? estimate : geometry::Pose::Identity();
    const eval::PoseError err = eval::pose_error(fr.record.camera_to_world, truth);
    fr.record.rotation_error_deg = err.rotation_deg;
    fr.record.translation_error_m = err.translation_m;
    fr.record.inliers = fr.ransac.inliers;
    fr.error = has_pose ? err
                        : eval::PoseError{std::numeric_limits<double>::infinity(),
                                          std::numeric_limits<double>::infinity()};
    result.frames.push_back(fr);
    if (options.on_frame) options.on_frame(i, total, result.frames.back().record);
  }

  std::vector<eval::PoseError> errors;
  std::vector<double> load, bb, hd, rs;
  for (const FrameResult& f : result.frames) {
    errors.push_back(f.error);
    load.push_back(f.timings.load_ms);
    bb.push_back(f.timings.backbone_ms);
    hd.push_back(f.timings.head_ms);
    rs.push_back(f.timings.ransac_ms);
  }
  result.accuracy = eval::summarize(errors);
  result.median = {eval::median(load), eval::median(bb), eval::median(hd), eval::median(rs)};
  auto mean = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? 0.0 : s / double(v.size());
  };
  result.mean = {mean(load), mean(bb), mean(hd), mean(rs)};
  return result;
}

std::string metrics_json(const EvaluationResult& r) {
  const eval::Accuracy& a = r.accuracy;
  JsonObject j;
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
  return j.str();
}

}  // namespace focustune::localize
