/* focustune C API: relocalize photos against a focustune map from any language or engine.
 *
 * Handles are opaque; every function returns an ft_status and, on failure, leaves a message for
 * the calling thread in ft_last_error(). No C++ exception or type crosses this header.
 *
 *   ft_context* ctx; ft_map* map; ft_localizer* loc; ft_pose pose;
 *   ft_context_create(NULL, 0, &ctx);                   NULL: the best device; 0: no validation
 *   ft_map_load(ctx, "scene.map", &map);
 *   ft_localizer_create(ctx, map, NULL, &loc);          NULL: the map's own backbone weights
 *   ft_localize(loc, &image, &intrinsics, &pose);       pose.camera_to_world, pose.inliers
 *   ft_localizer_destroy(loc); ft_map_destroy(map); ft_context_destroy(ctx);
 *
 * Poses are camera-to-world 4x4 matrices, row-major, OpenCV camera axes (x right, y down, z
 * forward). Pixel coordinates are continuous: pixel (i, j) covers [i, i+1) x [j, j+1).
 * A context, and the maps and localizers made with it, must be used from one thread at a time;
 * separate contexts may be used concurrently. */
#ifndef FOCUSTUNE_FOCUSTUNE_H
#define FOCUSTUNE_FOCUSTUNE_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#if defined(_WIN32)
#define FT_API __declspec(dllimport)
#elif defined(__GNUC__)
#define FT_API __attribute__((visibility("default")))
#else
#define FT_API
#endif

typedef enum ft_status {
  FT_OK = 0,
  FT_ERROR_INVALID_ARGUMENT = 1, /* a null pointer, a wrong size, an unusable value */
  FT_ERROR_IO = 2,               /* a file is missing or unreadable */
  FT_ERROR_FORMAT = 3,           /* a file is malformed (message names the file and what is wrong) */
  FT_ERROR_NO_DEVICE = 4,        /* no usable Vulkan device */
  FT_ERROR_UNSUPPORTED = 5,      /* the device lacks a feature focustune needs */
  FT_ERROR_OUT_OF_MEMORY = 6,    /* host or device memory */
  FT_ERROR_DEVICE_LOST = 7,
  FT_ERROR_VULKAN = 8,           /* any other Vulkan failure */
  FT_ERROR_INTERNAL = 9,         /* a bug: please report it */
  FT_ERROR_INTERRUPTED = 10      /* a long job was asked to stop */
} ft_status;

typedef enum ft_pixel_format {
  FT_PIXELS_GRAY8 = 1, /* one byte per pixel */
  FT_PIXELS_RGB8 = 3,  /* R, G, B bytes */
  FT_PIXELS_RGBA8 = 4  /* R, G, B, A bytes; alpha is ignored */
} ft_pixel_format;

typedef struct ft_image {
  const uint8_t* pixels;
  uint32_t width, height;
  size_t stride_bytes; /* bytes from one row to the next, >= width * format */
  ft_pixel_format format;
} ft_image;

typedef struct ft_intrinsics {
  double fx, fy, cx, cy; /* pixels of the image as passed to ft_localize */
} ft_intrinsics;

typedef struct ft_pose {
  int success;               /* 1: RANSAC found a pose with enough inliers */
  double camera_to_world[16]; /* row-major; all NaN when no hypothesis was found */
  uint32_t inliers;
  uint32_t head;             /* the ensemble head that gave the pose */
  double ms_backbone, ms_head, ms_ransac;
} ft_pose;

typedef struct ft_context ft_context;
typedef struct ft_map ft_map;
typedef struct ft_localizer ft_localizer;

/* "0.1.0 (git revision)". Never fails. */
FT_API const char* ft_version(void);

/* The message of this thread's last failed call ("" when none). Valid until the next call. */
FT_API const char* ft_last_error(void);

/* device: NULL or "" for the best device, else an index ("1") or a name substring.
 * validation: nonzero enables the Khronos validation layer (a validation message fails calls). */
FT_API ft_status ft_context_create(const char* device, int validation, ft_context** out);
FT_API void ft_context_destroy(ft_context* ctx);
/* The device's name, valid while the context lives. */
FT_API const char* ft_context_device_name(const ft_context* ctx);

FT_API ft_status ft_map_load(ft_context* ctx, const char* path, ft_map** out);
FT_API void ft_map_destroy(ft_map* map);
/* Heads (ensemble members) in the map, and the image rows queries are resized to. */
FT_API uint32_t ft_map_heads(const ft_map* map);
FT_API uint32_t ft_map_image_height(const ft_map* map);

/* backbone_weights: the backbone's weights file, or NULL for the weights embedded in the map
 * (maps carry them by default, so the map is the only file), else, for a map without them,
 * XFeat's default location ($FOCUSTUNE_SHARED/weights/xfeat/xfeat.onnx, else ../shared/...).
 * The map stays owned by the caller and may be destroyed after this call. */
FT_API ft_status ft_localizer_create(ft_context* ctx, const ft_map* map, const char* backbone_weights,
                                     ft_localizer** out);
FT_API void ft_localizer_destroy(ft_localizer* localizer);

/* A pose for one image. A frame that cannot be localized is not an error: it returns FT_OK with
 * pose->success = 0. */
FT_API ft_status ft_localize(ft_localizer* localizer, const ft_image* image, const ft_intrinsics* intrinsics,
                             ft_pose* pose);

#ifdef __cplusplus
}
#endif

#endif
