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
 * ft_mapper (below) makes a map from frames in memory, on the same device.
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

/* ft_context_create's arguments and the pipeline cache. Zero it, set struct_size to
 * sizeof(ft_context_options), then the fields wanted: a later version may add fields at the end
 * and reads only those struct_size covers. */
typedef struct ft_context_options {
  uint32_t struct_size;
  const char* device; /* as ft_context_create's */
  int validation;
  /* A folder (created if missing) where the driver's compiled pipelines are kept between runs,
   * one file per device, driver and focustune build: an app's cache folder, so that only the
   * first run compiles (most mobile drivers keep no cache of their own). A damaged or foreign
   * file is ignored and replaced. NULL or "": $FOCUSTUNE_PIPELINE_CACHE when set, else none;
   * "off": none. */
  const char* pipeline_cache_dir;
} ft_context_options;
FT_API ft_status ft_context_create_with_options(const ft_context_options* options, ft_context** out);
/* Writes the pipeline cache file now, if pipelines were compiled since it was read or last
 * written (ft_context_destroy does the same; an app the system may kill can call this after its
 * first localization). FT_OK without a cache folder; FT_ERROR_IO naming the file. */
FT_API ft_status ft_context_save_pipeline_cache(ft_context* ctx);
/* What became of the cache file when the context was made: "loaded N bytes from PATH", "none yet
 * at PATH", the reason a file was ignored, or "" without a cache folder. Valid while the context
 * lives. */
FT_API const char* ft_context_pipeline_cache_status(const ft_context* ctx);
FT_API void ft_context_destroy(ft_context* ctx);
/* The device's name, valid while the context lives. */
FT_API const char* ft_context_device_name(const ft_context* ctx);

FT_API ft_status ft_map_load(ft_context* ctx, const char* path, ft_map** out);
FT_API void ft_map_destroy(ft_map* map);
/* Heads (ensemble members) in the map, and the image rows queries are resized to. */
FT_API uint32_t ft_map_heads(const ft_map* map);
FT_API uint32_t ft_map_image_height(const ft_map* map);

/* backbone_weights: must be NULL: the backbone's weights come from the map (maps carry them by
 * default, so the map is the only file). This library reads no ONNX or PyTorch file; a map made
 * without them fails with FT_ERROR_UNSUPPORTED until `focustune embed MAP` stores them in it.
 * The map stays owned by the caller and may be destroyed after this call. */
FT_API ft_status ft_localizer_create(ft_context* ctx, const ft_map* map, const char* backbone_weights,
                                     ft_localizer** out);
FT_API void ft_localizer_destroy(ft_localizer* localizer);
/* With more clusters than `top`, each query runs only the heads of the `top` clusters whose
 * mapping frames look most like it (default 2; 0: every head), so that its cost stays flat as a
 * scene's clusters grow. Maps made before mapping views existed run every head. */
FT_API ft_status ft_localizer_set_top_clusters(ft_localizer* localizer, uint32_t top);

/* A pose for one image. A frame that cannot be localized is not an error: it returns FT_OK with
 * pose->success = 0. */
FT_API ft_status ft_localize(ft_localizer* localizer, const ft_image* image, const ft_intrinsics* intrinsics,
                             ft_pose* pose);

/* ---- Mapping on the device ----
 *
 * An app that captured a scene maps it where it runs: frames in memory (pixels, intrinsics,
 * camera-to-world pose), optionally the SfM points each frame observes (FocusTune sampling; none:
 * ACE's uniform sampling), `focustune map`'s settings by name, then one blocking run.
 *
 *   ft_mapper* mapper; ft_map* made;
 *   ft_mapper_create(ctx, template_map, &mapper);  the backbone (weights) of an existing map
 *   ft_mapper_set(mapper, "buffer", "200000");     any `focustune map` setting, as text
 *   ft_mapper_set_points(mapper, xyz, n);          optional: SfM points (then frames' observations)
 *   ft_mapper_add_frame(mapper, &frame);           per frame; pixels are copied
 *   ft_mapper_run(mapper, "scene.map", progress, user, &cancel, &made);
 *
 * The same frames, points and settings give the same map as `focustune map` (and the same map
 * for the same seed, run after run). */
typedef struct ft_mapper ft_mapper;

typedef struct ft_mapping_frame {
  ft_image image;             /* copied by ft_mapper_add_frame, as given (no conversion until used) */
  ft_intrinsics intrinsics;   /* of the image as passed */
  double camera_to_world[16]; /* row-major, OpenCV axes */
  /* FocusTune sampling: the points (indices into ft_mapper_set_points' array) this frame observes.
   * Where it saw them is not needed: the mask reprojects the points with the frame's pose. NULL
   * with observed_count 0 for a frame that observes none, or for uniform sampling. */
  const uint32_t* observed_points;
  uint32_t observed_count;
} ft_mapping_frame;

/* phase: "fill" (done, total: training instances gathered) or "train" (iterations). */
typedef void (*ft_progress_callback)(void* user, const char* phase, uint64_t done, uint64_t total);

/* backbone_source: a map whose embedded backbone weights the new map is made with (any map made
 * with focustune's default --embed-backbone, or `focustune embed`; fp32-embedded weights give
 * exactly the map `focustune map` makes from the ONNX file). It may be destroyed after this call. */
FT_API ft_status ft_mapper_create(ft_context* ctx, const ft_map* backbone_source, ft_mapper** out);
FT_API void ft_mapper_destroy(ft_mapper* mapper);
/* A `focustune map` setting by its flag name ("buffer", "samples-per-image", "epochs", "sampling",
 * "radius", "seed", "clusters", ...; `focustune map --help` lists them), value as on the command
 * line ("true"/"false" for switches). Settings that name files of the command (scene, sfm,
 * weights, backbone, max-frames, debug-*) are FT_ERROR_INVALID_ARGUMENT. Unset: the command's
 * defaults, with sampling "focus" when points are given and "uniform" otherwise. */
FT_API ft_status ft_mapper_set(ft_mapper* mapper, const char* setting, const char* value);
/* xyz: 3 * count doubles, world coordinates. Replaces earlier points; call before adding frames
 * that observe them. */
FT_API ft_status ft_mapper_set_points(ft_mapper* mapper, const double* xyz, size_t count);
FT_API ft_status ft_mapper_add_frame(ft_mapper* mapper, const ft_mapping_frame* frame);
/* Maps the frames added so far. path: NULL, or the file to write (atomically: an existing file is
 * only replaced by a complete map). progress may be NULL; it is called on this thread. cancel: NULL,
 * or a flag another thread may set nonzero to stop the run (FT_ERROR_INTERRUPTED, nothing written).
 * out: NULL, or receives the map, ready for ft_localizer_create (destroy it with ft_map_destroy). */
FT_API ft_status ft_mapper_run(ft_mapper* mapper, const char* path, ft_progress_callback progress, void* user,
                               const volatile int* cancel, ft_map** out);

#ifdef __cplusplus
}
#endif

#endif
