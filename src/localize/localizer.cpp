#include "localize/localizer.h"

#include <algorithm>
#include <cmath>

#include "common/error.h"
#include "common/number_text.h"
#include "common/parse_number.h"
#include "common/stopwatch.h"
#include "gpu/scratch_buffer.h"
#include "backbone/global_descriptor.h"
#include "localize/cluster_selection.h"
#include "localize/head_inference.h"
#include "map/map_file.h"
#include "nn/ops/image_warp.h"

namespace focustune::localize {
namespace {

using Clock = SteadyClock;

}  // namespace

HeadSource head_source_from_map(const std::string& map_path) { return head_source_from_map(map::read_map(map_path), map_path); }

HeadSource head_source_from_map(map::Map m, const std::string& map_path) {
  HeadSource s;
  s.heads = std::move(m.clusters);
  s.backbone.name = m.backbone;
  s.backbone_hash = m.backbone_hash;
  if (m.embedded_backbone) {
    s.backbone.in_memory = m.embedded_backbone->weights;
    s.backbone.weights = map_path + " (embedded backbone)";
    s.embedded_weights = true;
  }
  s.gray = image::gray_mode_from_name(m.gray_mode).value_or(image::GrayMode::MeanRgb);
  s.height = m.image_height;
  s.origin = map_path;
  s.views = std::move(m.views);
  // Strict, like the map's own header fields: a setting the reader would misread is an error.
  const auto recorded = [&](const char* key, double max) -> double {
    const auto it = m.metadata.find(key);
    if (it == m.metadata.end()) return 0;
    const Parsed<double> p = parse_real(it->second);
    const double v = p.value;
    if (!p || !std::isfinite(v) || v < 0 || v > max)
      fail(ErrorCode::Format, map_path + ": map metadata '" + key + "' is '" + it->second +
                                  "', expected a number in 0.." + number_text(max, 6));
    return v;
  };
  const double hypotheses = recorded("query_hypotheses", 1u << 20);
  if (hypotheses != std::floor(hypotheses))
    fail(ErrorCode::Format, map_path + ": map metadata 'query_hypotheses' is not a whole number");
  s.query_hypotheses = uint32_t(hypotheses);
  s.query_threshold_px = recorded("query_threshold", 1e4);
  s.query_refine_threshold_px = recorded("query_refine_threshold", 1e4);
  return s;
}

pose::RansacOptions ransac_from_the_map() {
  pose::RansacOptions o;
  o.hypotheses = 0;
  o.threshold_px = 0;
  o.refine_threshold_px = -1;
  return o;
}

pose::RansacOptions query_ransac(const pose::RansacOptions& asked, const HeadSource& source) {
  const pose::RansacOptions dsac;
  pose::RansacOptions o = asked;
  if (o.hypotheses == 0) o.hypotheses = source.query_hypotheses ? source.query_hypotheses : dsac.hypotheses;
  if (o.threshold_px == 0) o.threshold_px = source.query_threshold_px > 0 ? source.query_threshold_px : dsac.threshold_px;
  if (o.refine_threshold_px < 0) o.refine_threshold_px = source.query_refine_threshold_px;
  // Errors are clamped at max_error_px (100 px), which must not fall below the threshold.
  o.max_error_px = std::max(o.max_error_px, o.threshold_px);
  return o;
}

Localizer::Localizer(gpu::Context& ctx, const HeadSource& source, const LocalizerOptions& options)
    : ctx_(ctx), options_(options), height_(options.height ? options.height : source.height) {
  options_.ransac = query_ransac(options.ransac, source);
  if (source.heads.empty()) fail(ErrorCode::InvalidArgument, "localize: " + source.origin + " holds no head");
  if (height_ < 8) fail(ErrorCode::InvalidArgument, "localize: the query height must be at least 8 rows");
  // A map with a tuned tail runs the backbone up to the tail and the tail in its heads.
  backbone::BackboneOptions bo = source.backbone;
  if (source.heads.front().spec.has_tail()) bo.output = backbone::BackboneOutput::TailPatches;
  net_ = backbone::create_backbone(ctx, bo);
  // A map's own embedded weights may be rounded to fp16, so their hash is not the mapping one.
  if (source.backbone_hash && !source.embedded_weights && *source.backbone_hash != net_->weights_hash())
    fail(ErrorCode::InvalidArgument, "localize: " + source.origin + " was made with other " + source.backbone.name +
                                         " weights than " + source.backbone.weights + " (weights hash differs)");
  for (const head::HeadParams& h : source.heads) {
    if (net_->channels() != h.spec.input_channels())
      fail(ErrorCode::InvalidArgument, "localize: the head of " + source.origin + " takes " +
                                           std::to_string(h.spec.input_channels()) + "-d input but backbone " +
                                           net_->name() + " gives " + std::to_string(net_->channels()));
    heads_.push_back(std::make_unique<HeadInference>(ctx, h));
  }
  gray_ = net_->gray_conversion();
  if (source.gray) gray_.mode = *source.gray;
  if (source.views.size() == source.heads.size()) views_ = source.views;
}

Localizer::~Localizer() = default;

Localization Localizer::localize(const image::RgbaImage& img, const geometry::Intrinsics& K) {
  if (!(K.fx > 0) || !(K.fy > 0) || !std::isfinite(K.cx) || !std::isfinite(K.cy))
    fail(ErrorCode::InvalidArgument, "localize: intrinsics need positive focal lengths and a finite principal point");
  Localization out;
  const image::WarpPlan plan = image::plan_warp(img.width, img.height, K, height_, image::Augmentation{});
  if (plan.width == 0 || plan.height == 0)
    fail(ErrorCode::InvalidArgument, "localize: a " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                                         " image resized to " + std::to_string(height_) + " rows is empty");
  out.intrinsics = plan.intrinsics;
  out.width = plan.width;
  out.height = plan.height;

  const VkDeviceSize pixels = VkDeviceSize(plan.width) * plan.height;
  const backbone::FeatureSize fs = net_->feature_size(plan.height, plan.width);
  const uint32_t cells = fs.height * fs.width;
  const VkDeviceSize fbytes = VkDeviceSize(net_->channels()) * cells * nn::dtype_bytes(net_->feature_dtype());
  gpu::ensure_buffer_size(ctx_, gray_buf_, pixels * 4, "localize: gray");
  gpu::ensure_buffer_size(ctx_, mask_buf_, pixels * 4, "localize: mask");
  gpu::ensure_buffer_size(ctx_, features_, fbytes, "localize: features");

  // Without a selection the backbone and every head go in one submit; with one, the heads wait
  // for the query's global descriptor. The marks split the device time.
  const bool selecting = options_.top_clusters > 0 && options_.top_clusters < heads_.size() && !views_.empty();
  auto t0 = Clock::now();
  const gpu::Buffer rgba = nn::upload_image(ctx_, img);
  gpu::Stream s(ctx_);
  s.mark();
  nn::warp_to_gray(s, rgba, plan, gray_, img.mean_gray, {&gray_buf_, 0, pixels * 4}, {&mask_buf_, 0, pixels * 4});
  net_->forward(s, {&gray_buf_, 0, pixels * 4}, plan.height, plan.width, {&features_, 0, fbytes});
  s.mark();
  std::vector<uint32_t> run(heads_.size());
  for (uint32_t h = 0; h < run.size(); ++h) run[h] = h;
  if (selecting) {
    s.submit();
    const std::vector<float> q =
        backbone::download_global_descriptor(ctx_, features_, net_->feature_dtype(), net_->channels(), cells);
    run = select_clusters(q, views_, uint32_t(heads_.size()), options_.top_clusters);
  }
  for (uint32_t h : run) heads_[h]->forward(s, {&features_, 0, fbytes}, net_->feature_dtype(), cells);
  s.mark();
  s.submit();
  std::vector<std::vector<double>> scene(heads_.size());
  for (uint32_t h : run) scene[h] = heads_[h]->download_scene_coordinates();
  const double wall_ms = ms_since(t0);
  const std::vector<double> phases = s.take_mark_intervals_ms();
  if (phases.size() == 2) {
    out.backbone_ms = phases[0];
    out.head_ms = wall_ms - phases[0];  // the heads' device time, the download and the submit overhead
  } else {
    out.backbone_ms = wall_ms;  // no timestamps: the split is unknown
  }
  out.heads_run = run;

  // Cell (x, y) covers pixels [8x, 8x + 8) x [8y, 8y + 8) of the resized image, so its centre
  // is at (8x + 4, 8y + 4) in continuous coordinates, as ACE's RANSAC uses it.
  pose::Correspondences corr;
  corr.pixels.resize(cells);
  corr.points.resize(cells);
  for (uint32_t y = 0; y < fs.height; ++y)
    for (uint32_t x = 0; x < fs.width; ++x) corr.pixels[size_t(y) * fs.width + x] = {8.0 * x + 4.0, 8.0 * y + 4.0};

  t0 = Clock::now();
  out.head_inliers.assign(heads_.size(), 0);
  for (const uint32_t h : run) {
    const std::vector<double>& sc = scene[h];
    for (uint32_t c = 0; c < cells; ++c) corr.points[c] = {sc[size_t(c) * 3], sc[size_t(c) * 3 + 1], sc[size_t(c) * 3 + 2]};
    geometry::Pose pose = geometry::Pose::Constant(std::numeric_limits<double>::quiet_NaN());
    pose::RansacStats st;
    pose::estimate_pose(corr, plan.intrinsics, options_.ransac, &pose, &st);
    out.head_inliers[h] = st.inliers;
    // The most inliers wins; a head without any hypothesis never does. Ties keep the first head.
    const bool found = pose.allFinite();
    if (found && (!out.camera_to_world.allFinite() || st.inliers > out.inliers)) {
      out.camera_to_world = pose;
      out.inliers = st.inliers;
      out.head = static_cast<uint32_t>(h);
      out.ransac = st;
      out.success = st.success;
    } else if (!out.camera_to_world.allFinite() && h == run.front()) {
      out.ransac = st;  // keeps the failure reason when no head finds anything
    }
  }
  out.ransac_ms = ms_since(t0);
  out.cells_x = fs.width;
  out.cells_y = fs.height;
  out.scene_coordinates = std::move(scene[out.head]);
  // The resize changes no rotation, so the pose in the resized image is the original camera's.
  return out;
}

}  // namespace focustune::localize
