// The C API (include/focustune/focustune.h) over the C++ library: handles own the C++ objects,
// every entry point catches everything and turns it into a status plus a thread-local message.
#include "focustune/focustune.h"

#include <cmath>
#include <exception>
#include <limits>
#include <memory>
#include <new>
#include <string>

#include "backbone/backbone.h"
#include "common/error.h"
#include "common/version.h"
#include "common/shared_data.h"
#include "gpu/context.h"
#include "image/image.h"
#include "localize/localizer.h"

struct ft_context {
  std::unique_ptr<focustune::gpu::Context> ctx;
};

struct ft_map {
  ft_context* context = nullptr;
  focustune::localize::HeadSource source;
};

struct ft_localizer {
  ft_context* context = nullptr;
  std::unique_ptr<focustune::localize::Localizer> localizer;
};

namespace {

using focustune::Error;
using focustune::ErrorCode;

thread_local std::string last_error;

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
  last_error = message;
  return FT_ERROR_INVALID_ARGUMENT;
}

template <class Body>
ft_status guarded(Body&& body) {
  try {
    body();
    last_error.clear();
    return FT_OK;
  } catch (const Error& e) {
    last_error = e.what();
    return status_of(e.code());
  } catch (const std::bad_alloc&) {
    last_error = "out of host memory";
    return FT_ERROR_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    last_error = std::string("internal error: ") + e.what();
    return FT_ERROR_INTERNAL;
  } catch (...) {
    last_error = "internal error: unknown exception";
    return FT_ERROR_INTERNAL;
  }
}

}  // namespace

extern "C" {

const char* ft_version(void) { return focustune::version_string(); }

const char* ft_last_error(void) { return last_error.c_str(); }

ft_status ft_context_create(const char* device, int validation, ft_context** out) {
  if (!out) return invalid("ft_context_create: out is NULL");
  *out = nullptr;
  return guarded([&] {
    focustune::gpu::ContextOptions o;
    if (device) o.device = device;
    o.validation = validation != 0;
    auto c = std::make_unique<ft_context>();
    c->ctx = std::make_unique<focustune::gpu::Context>(o);
    *out = c.release();
  });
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
    focustune::localize::HeadSource source = map->source;
    focustune::localize::choose_backbone_weights(source, backbone_weights ? backbone_weights : "", [&] {
      const std::string file = focustune::backbone::shared_weights_file(source.backbone.name);
      if (file.empty())
        focustune::fail(ErrorCode::InvalidArgument, "ft_localizer_create: the map's " + source.backbone.name +
                                                        " backbone has no default weights; pass backbone_weights");
      return focustune::find_shared_file(file, "");
    });
    auto l = std::make_unique<ft_localizer>();
    l->context = ctx;
    l->localizer = std::make_unique<focustune::localize::Localizer>(*ctx->ctx, source);
    *out = l.release();
  });
}

void ft_localizer_destroy(ft_localizer* localizer) { delete localizer; }

ft_status ft_localize(ft_localizer* localizer, const ft_image* image, const ft_intrinsics* K, ft_pose* pose) {
  if (!pose) return invalid("ft_localize: pose is NULL");
  pose->success = 0;
  for (double& v : pose->camera_to_world) v = std::numeric_limits<double>::quiet_NaN();
  pose->inliers = pose->head = 0;
  pose->ms_backbone = pose->ms_head = pose->ms_ransac = 0;
  if (!localizer) return invalid("ft_localize: localizer is NULL");
  if (!image) return invalid("ft_localize: image is NULL");
  if (!K) return invalid("ft_localize: intrinsics is NULL");
  if (!image->pixels) return invalid("ft_localize: image pixels are NULL");
  if (image->width == 0 || image->height == 0) return invalid("ft_localize: the image is empty");
  const uint32_t channels = static_cast<uint32_t>(image->format);
  if (channels != 1 && channels != 3 && channels != 4)
    return invalid("ft_localize: unknown pixel format " + std::to_string(channels));
  if (image->stride_bytes < size_t(image->width) * channels)
    return invalid("ft_localize: stride " + std::to_string(image->stride_bytes) + " bytes is less than a row (" +
                   std::to_string(size_t(image->width) * channels) + " bytes)");
  if (!(K->fx > 0) || !(K->fy > 0) || !std::isfinite(K->fx) || !std::isfinite(K->fy) || !std::isfinite(K->cx) ||
      !std::isfinite(K->cy))
    return invalid("ft_localize: intrinsics need finite positive focal lengths and a finite principal point");
  return guarded([&] {
    const focustune::image::RgbaImage img = focustune::image::image_from_pixels(
        image->pixels, image->width, image->height, channels, image->stride_bytes);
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
