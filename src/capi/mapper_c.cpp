// ft_mapper (include/focustune/focustune.h): mapping from frames in memory, through the same
// mapping::map_scene as `focustune map`, with the settings table the command parses its flags with.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "capi/handles.h"
#include "common/error.h"
#include "geometry/camera.h"
#include "image/image.h"
#include "mapping/map_inputs.h"
#include "mapping/map_options.h"
#include "mapping/map_scene.h"
#include "mapping/map_settings.h"
#include "scene/dataset.h"
#include "scene/sfm_model.h"

namespace {

using focustune::ErrorCode;
using focustune::fail;
using focustune::capi::guarded;
using focustune::capi::invalid;
namespace mapping = focustune::mapping;
namespace scene = focustune::scene;

// A frame's pixels as the app gave them, rows packed; decoded to RGBA when the fill reaches it.
struct StoredImage {
  std::vector<uint8_t> bytes;
  uint32_t width = 0, height = 0, channels = 0;
};

// The settings that name the command's files, or what the map's backbone already fixes.
bool names_a_file(const std::string& setting) {
  static const std::vector<std::string> names = {"scene", "map", "sfm", "max_frames", "backbone", "weights",
                                                 "debug_dir", "debug_visits", "debug_buffer"};
  return std::find(names.begin(), names.end(), setting) != names.end();
}

bool finite(const double* v, size_t n) {
  for (size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return false;
  return true;
}

}  // namespace

struct ft_mapper {
  ft_context* context = nullptr;
  mapping::MapOptions options;
  bool sampling_set = false;
  std::vector<StoredImage> images;
  scene::Dataset frames;
  scene::SfmModel model;  // one image per frame, in frame order, once points are set
  bool has_points = false;
};

extern "C" {

ft_status ft_mapper_create(ft_context* ctx, const ft_map* backbone_source, ft_mapper** out) {
  if (!out) return invalid("ft_mapper_create: out is NULL");
  *out = nullptr;
  if (!ctx) return invalid("ft_mapper_create: context is NULL");
  if (!backbone_source) return invalid("ft_mapper_create: backbone_source is NULL");
  if (backbone_source->context != ctx) return invalid("ft_mapper_create: the map was loaded with another context");
  return guarded([&] {
    const focustune::localize::HeadSource& src = backbone_source->source;
    if (!src.embedded_weights)
      fail(ErrorCode::Unsupported, "ft_mapper_create: " + src.origin +
                                       " has no embedded backbone weights; store them with `focustune embed " +
                                       src.origin + " --fp32`");
    auto m = std::make_unique<ft_mapper>();
    m->context = ctx;
    m->options.backbone.name = src.backbone.name;
    m->options.backbone.weights = src.backbone.weights;
    m->options.backbone.in_memory = src.backbone.in_memory;
    m->frames.root = "frames in memory";
    *out = m.release();
  });
}

void ft_mapper_destroy(ft_mapper* mapper) { delete mapper; }

ft_status ft_mapper_set(ft_mapper* mapper, const char* setting, const char* value) {
  if (!mapper) return invalid("ft_mapper_set: mapper is NULL");
  if (!setting || !value) return invalid("ft_mapper_set: setting or value is NULL");
  std::string name = setting;
  while (name.rfind("-", 0) == 0) name.erase(0, 1);
  std::replace(name.begin(), name.end(), '-', '_');
  if (names_a_file(name))
    return invalid("ft_mapper_set: '" + std::string(setting) + "' names a file or the backbone of the command; " +
                   "the mapper takes frames, points and the template map's backbone instead");
  return guarded([&] {
    const mapping::MapSetting* s = mapping::find_map_setting(name);
    if (!s)
      fail(ErrorCode::InvalidArgument, "ft_mapper_set: no setting named '" + std::string(setting) +
                                           "' (`focustune map --help` lists them)");
    s->parse(mapper->options, value);
    mapper->sampling_set = mapper->sampling_set || name == "sampling";
  });
}

ft_status ft_mapper_set_points(ft_mapper* mapper, const double* xyz, size_t count) {
  if (!mapper) return invalid("ft_mapper_set_points: mapper is NULL");
  if (!xyz && count) return invalid("ft_mapper_set_points: xyz is NULL");
  if (!finite(xyz, 3 * count)) return invalid("ft_mapper_set_points: a point is not finite");
  return guarded([&] {
    mapper->model.points.clear();
    for (size_t i = 0; i < count; ++i) mapper->model.points.emplace_back(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
    mapper->model.path = "points in memory";
    mapper->has_points = true;
  });
}

ft_status ft_mapper_add_frame(ft_mapper* mapper, const ft_mapping_frame* frame) {
  if (!mapper) return invalid("ft_mapper_add_frame: mapper is NULL");
  if (!frame) return invalid("ft_mapper_add_frame: frame is NULL");
  const std::string what = "ft_mapper_add_frame (frame " + std::to_string(mapper->frames.frames.size()) + ")";
  const ft_intrinsics& K = frame->intrinsics;
  if (!(K.fx > 0) || !(K.fy > 0) || !finite(&K.fx, 4))
    return invalid(what + ": intrinsics need finite positive focal lengths and a finite principal point");
  if (!finite(frame->camera_to_world, 16)) return invalid(what + ": the pose is not finite");
  if (frame->observed_count && !frame->observed_points) return invalid(what + ": observed_points is NULL");
  if (frame->observed_count && !mapper->has_points)
    return invalid(what + ": observes points, but none were given (ft_mapper_set_points)");
  for (uint32_t i = 0; i < frame->observed_count; ++i)
    if (frame->observed_points[i] >= mapper->model.points.size())
      return invalid(what + ": observes point " + std::to_string(frame->observed_points[i]) + " of " +
                     std::to_string(mapper->model.points.size()));
  return guarded([&] {
    focustune::capi::check_image(&frame->image, what);
    focustune::geometry::Pose pose;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) pose(r, c) = frame->camera_to_world[4 * r + c];
    const std::string problem = focustune::geometry::rigid_pose_problem(pose);
    if (!problem.empty()) fail(ErrorCode::InvalidArgument, what + ": " + problem);
    const ft_image& im = frame->image;
    StoredImage stored{{}, im.width, im.height, static_cast<uint32_t>(im.format)};
    const size_t row = size_t(im.width) * stored.channels;
    stored.bytes.resize(row * im.height);
    for (uint32_t y = 0; y < im.height; ++y)
      std::copy_n(im.pixels + y * im.stride_bytes, row, stored.bytes.data() + y * row);

    scene::Frame f;
    f.name = "frame" + std::to_string(mapper->frames.frames.size());
    f.camera_to_world = pose;
    f.K = {K.fx, K.fy, K.cx, K.cy};
    scene::SfmImage observed;
    observed.name = f.name;
    observed.observed_points.assign(frame->observed_points, frame->observed_points + frame->observed_count);
    mapper->images.push_back(std::move(stored));
    mapper->frames.frames.push_back(std::move(f));
    mapper->model.images.push_back(std::move(observed));
  });
}

ft_status ft_mapper_run(ft_mapper* mapper, const char* path, ft_progress_callback progress, void* user,
                        const volatile int* cancel, ft_map** out) {
  if (out) *out = nullptr;
  if (!mapper) return invalid("ft_mapper_run: mapper is NULL");
  return guarded([&] {
    mapping::MapOptions o = mapper->options;
    o.out = path ? path : "";
    o.input.scene = mapper->frames.root;
    if (!mapper->sampling_set)
      o.sampling.mode = mapper->has_points ? mapping::SamplingMode::Focus : mapping::SamplingMode::Uniform;
    if (progress)
      o.progress = [progress, user](const mapping::MapProgress& p) {
        progress(user, p.phase == mapping::MapProgress::Phase::Fill ? "fill" : "train", p.done, p.total);
      };
    if (cancel) o.stop_requested = [cancel] { return *cancel != 0; };

    std::optional<scene::SfmModel> model;
    std::vector<int32_t> model_image;
    if (o.sampling.mode == mapping::SamplingMode::Focus) {
      if (!mapper->has_points)
        fail(ErrorCode::InvalidArgument, "ft_mapper_run: focus sampling needs SfM points (ft_mapper_set_points)");
      model = mapper->model;
      for (size_t i = 0; i < mapper->frames.frames.size(); ++i) model_image.push_back(int32_t(i));
    }
    const std::vector<StoredImage>& images = mapper->images;
    mapping::FrameImages decode = [&images](uint32_t i) {
      const StoredImage& s = images.at(i);
      return focustune::image::image_from_pixels(s.bytes.data(), s.width, s.height, s.channels,
                                                 size_t(s.width) * s.channels);
    };
    const mapping::MapInputs in = mapping::make_map_inputs(mapper->frames, std::move(decode), std::move(model),
                                                           std::move(model_image), o.clusters, o.seed,
                                                           mapper->frames.root);
    mapping::MappedScene made = mapping::map_scene(*mapper->context->ctx, in, o);
    if (out) {
      auto m = std::make_unique<ft_map>();
      m->context = mapper->context;
      m->source = focustune::localize::head_source_from_map(std::move(made.map), path ? path : "the map just made");
      *out = m.release();
    }
  });
}

}  // extern "C"
