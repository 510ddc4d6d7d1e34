// The C API (include/focustune/focustune.h) over the C++ library: handles own the C++ objects,
// every entry point catches everything and turns it into a status plus a thread-local message.
#include "focustune/focustune.h"

#include <cmath>
#include <cstddef>
#include <exception>
#include <limits>
#include <memory>
#include <new>
#include <string>

#include "capi/handles.h"
#include "common/error.h"
#include "common/version.h"
#include "gpu/context.h"
#include "image/image.h"
#include "localize/localizer.h"

namespace focustune::capi {

std::string& last_error() {
  thread_local std::string message;
  return message;
}

ft_status status_of(ErrorCode code) {
  switch (code) {
    case ErrorCode::InvalidArgument: return FT_ERROR_INVALID_ARGUMENT;
    case ErrorCode::Io: return FT_ERROR_IO;
    case ErrorCode::Format: return FT_ERROR_FORMAT;
    case ErrorCode::NoDevice: return FT_ERROR_NO_DEVICE;
    case ErrorCode::Unsupported: return FT_ERROR_UNSUPPORTED;
    case ErrorCode::OutOfMemory: return FT_ERROR_OUT_OF_MEMORY;
    case ErrorCode::DeviceLost: return FT_ERROR_DEVICE_LOST;
    case ErrorCode::Vulkan: return FT_ERROR_VULKAN;
    case ErrorCode::Internal: return FT_ERROR_INTERNAL;
    case ErrorCode::Interrupted: return FT_ERROR_INTERRUPTED;
  }
  return FT_ERROR_INTERNAL;
}

ft_status invalid(const std::string& message) {
  last_error() = message;
  return FT_ERROR_INVALID_ARGUMENT;
}

void check_image(const ft_image* image, const std::string& what) {
  const auto bad = [&](const std::string& m) { fail(ErrorCode::InvalidArgument, what + ": " + m); };
  if (!image) bad("image is NULL");
  if (!image->pixels) bad("image pixels are NULL");
  if (image->width == 0 || image->height == 0) bad("the image is empty");
  const uint32_t channels = static_cast<uint32_t>(image->format);
  if (channels != 1 && channels != 3 && channels != 4) bad("unknown pixel format " + std::to_string(channels));
  if (image->stride_bytes < size_t(image->width) * channels)
    bad("stride " + std::to_string(image->stride_bytes) + " bytes is less than a row (" +
        std::to_string(size_t(image->width) * channels) + " bytes)");
}

}  // namespace focustune::capi

namespace {

using focustune::ErrorCode;
using focustune::capi::guarded;
using focustune::capi::invalid;

// Both constructors' work once their arguments are checked; `pipeline_cache_dir` may be NULL.
ft_status create_context(const char* device, int validation, const char* pipeline_cache_dir, ft_context** out) {
  return guarded([&] {
    focustune::gpu::ContextOptions o;
    if (device) o.device = device;
    o.validation = validation != 0;
    if (pipeline_cache_dir) o.pipeline_cache_dir = pipeline_cache_dir;
    auto c = std::make_unique<ft_context>();
    c->ctx = std::make_unique<focustune::gpu::Context>(o);
    *out = c.release();
  });
}

}  // namespace

extern "C" {

const char* ft_version(void) { return focustune::version_string(); }

const char* ft_last_error(void) { return focustune::capi::last_error().c_str(); }

ft_status ft_context_create(const char* device, int validation, ft_context** out) {
  if (!out) return invalid("ft_context_create: out is NULL");
  *out = nullptr;
  return create_context(device, validation, nullptr, out);
}

ft_status ft_context_create_with_options(const ft_context_options* options, ft_context** out) {
  if (!out) return invalid("ft_context_create_with_options: out is NULL");
  *out = nullptr;
  if (!options) return invalid("ft_context_create_with_options: options is NULL");
  // The fields this version knows; a caller built against an older header sets a smaller size.
  const size_t known = offsetof(ft_context_options, pipeline_cache_dir) + sizeof(options->pipeline_cache_dir);
  if (options->struct_size < offsetof(ft_context_options, validation) + sizeof(options->validation))
    return invalid("ft_context_create_with_options: struct_size " + std::to_string(options->struct_size) +
                   " is too small; set it to sizeof(ft_context_options)");
  return create_context(options->device, options->validation,
                        options->struct_size >= known ? options->pipeline_cache_dir : nullptr, out);
}

ft_status ft_context_save_pipeline_cache(ft_context* ctx) {
  if (!ctx) return invalid("ft_context_save_pipeline_cache: context is NULL");
  return guarded([&] { ctx->ctx->pipelines().save(); });
}

const char* ft_context_pipeline_cache_status(const ft_context* ctx) {
  return ctx ? ctx->ctx->pipelines().persist_status().c_str() : "";
}

void ft_context_destroy(ft_context* ctx) { delete ctx; }

const char* ft_context_device_name(const ft_context* ctx) { return ctx ? ctx->ctx->info().name.c_str() : ""; }

ft_status ft_map_load(ft_context* ctx, const char* path, ft_map** out) {
  if (!out) return invalid("ft_map_load: out is NULL");
  *out = nullptr;
  if (!ctx) return invalid("ft_map_load: context is NULL");
  if (!path || !*path) return invalid("ft_map_load: path is NULL or empty");
  return guarded([&] {
    auto m = std::make_unique<ft_map>();
    m->context = ctx;
    m->source = focustune::localize::head_source_from_map(path);
    *out = m.release();
  });
}

void ft_map_destroy(ft_map* map) { delete map; }

uint32_t ft_map_heads(const ft_map* map) { return map ? static_cast<uint32_t>(map->source.heads.size()) : 0; }

uint32_t ft_map_image_height(const ft_map* map) { return map ? map->source.height : 0; }

ft_status ft_localizer_create(ft_context* ctx, const ft_map* map, const char* backbone_weights, ft_localizer** out) {
  if (!out) return invalid("ft_localizer_create: out is NULL");
  *out = nullptr;
  if (!ctx) return invalid("ft_localizer_create: context is NULL");
  if (!map) return invalid("ft_localizer_create: map is NULL");
  if (map->context != ctx) return invalid("ft_localizer_create: the map was loaded with another context");
  return guarded([&] {
    // The runtime reads no ONNX or .pt file (that needs protobuf and libzip): the weights come
    // inside the map.
    if (backbone_weights && *backbone_weights)
      focustune::fail(ErrorCode::Unsupported,
                      std::string("ft_localizer_create: backbone_weights '") + backbone_weights +
                          "': this library reads no weights files; store them in the map with `focustune embed " +
                          map->source.origin + " --weights " + backbone_weights + "` and pass NULL");
    if (!map->source.embedded_weights)
      focustune::fail(ErrorCode::Unsupported, "ft_localizer_create: " + map->source.origin +
                                                  " has no embedded backbone weights; store them with `focustune "
                                                  "embed " + map->source.origin + "`");
    const focustune::localize::HeadSource& source = map->source;
    auto l = std::make_unique<ft_localizer>();
    l->context = ctx;
    l->localizer = std::make_unique<focustune::localize::Localizer>(*ctx->ctx, source);
    *out = l.release();
  });
}

void ft_localizer_destroy(ft_localizer* localizer) { delete localizer; }

ft_status ft_localizer_set_top_clusters(ft_localizer* localizer, uint32_t top) {
  if (!localizer) return invalid("ft_localizer_set_top_clusters: localizer is NULL");
  localizer->localizer->set_top_clusters(top);
  return FT_OK;
}

ft_status ft_localize(ft_localizer* localizer, const ft_image* image, const ft_intrinsics* K, ft_pose* pose) {
  if (!pose) return invalid("ft_localize: pose is NULL");
  pose->success = 0;
  for (double& v : pose->camera_to_world) v = std::numeric_limits<double>::quiet_NaN();
  pose->inliers = pose->head = 0;
  pose->ms_backbone = pose->ms_head = pose->ms_ransac = 0;
  if (!localizer) return invalid("ft_localize: localizer is NULL");
  if (!K) return invalid("ft_localize: intrinsics is NULL");
  const ft_status image_ok = guarded([&] { focustune::capi::check_image(image, "ft_localize"); });
  if (image_ok != FT_OK) return image_ok;
  if (!(K->fx > 0) || !(K->fy > 0) || !std::isfinite(K->fx) || !std::isfinite(K->fy) || !std::isfinite(K->cx) ||
      !std::isfinite(K->cy))
    return invalid("ft_localize: intrinsics need finite positive focal lengths and a finite principal point");
  return guarded([&] {
    const focustune::image::RgbaImage img = focustune::image::image_from_pixels(
        image->pixels, image->width, image->height, static_cast<uint32_t>(image->format), image->stride_bytes);
    const focustune::localize::Localization loc = localizer->localizer->localize(img, {K->fx, K->fy, K->cx, K->cy});
    pose->success = loc.success ? 1 : 0;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) pose->camera_to_world[4 * r + c] = loc.camera_to_world(r, c);
    pose->inliers = loc.inliers;
    pose->head = loc.head;
    pose->ms_backbone = loc.backbone_ms;
    pose->ms_head = loc.head_ms;
    pose->ms_ransac = loc.ransac_ms;
  });
}

}  // extern "C"
