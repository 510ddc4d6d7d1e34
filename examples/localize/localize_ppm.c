/* Embedding example: localize one photo (binary PPM, P6) against a focustune map through the C
 * API, and print its camera-to-world pose.
 *
 *   localize_ppm MAP IMAGE.ppm FX FY CX CY
 *   localize_ppm --version
 *
 * The map is the only file: it carries the backbone's weights (`focustune embed` adds them to an
 * older map). A real application hands over its camera frames the same way (ft_image: pixels, size, stride,
 * format). Exit code 0 when localized, 1 when not, 2 on bad arguments, 3 on any other failure. */
#include <focustune/focustune.h>

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static unsigned char* read_ppm(const char* path, uint32_t* width, uint32_t* height) {
  FILE* f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "localize_ppm: cannot open %s\n", path);
    return NULL;
  }
  unsigned w = 0, h = 0, maxval = 0;
  unsigned char* pixels = NULL;
  if (fscanf(f, "P6 %u %u %u", &w, &h, &maxval) != 3 || maxval != 255 || w == 0 || h == 0 || fgetc(f) == EOF) {
    fprintf(stderr, "localize_ppm: %s is not an 8-bit binary PPM (P6)\n", path);
  } else if ((pixels = (unsigned char*)malloc((size_t)w * h * 3)) != NULL &&
             fread(pixels, 1, (size_t)w * h * 3, f) != (size_t)w * h * 3) {
    fprintf(stderr, "localize_ppm: %s is truncated\n", path);
    free(pixels);
    pixels = NULL;
  }
  fclose(f);
  *width = w;
  *height = h;
  return pixels;
}

static int fail(const char* what, ft_status status) {
  fprintf(stderr, "localize_ppm: %s failed (status %d): %s\n", what, (int)status, ft_last_error());
  return 3;
}

int main(int argc, char** argv) {
  if (argc == 2 && strcmp(argv[1], "--version") == 0) {
    printf("focustune %s\n", ft_version());
    return 0;
  }
  if (argc != 7) {
    fprintf(stderr, "usage: localize_ppm MAP IMAGE.ppm FX FY CX CY\n");
    return 2;
  }
  ft_intrinsics k = {atof(argv[3]), atof(argv[4]), atof(argv[5]), atof(argv[6])};
  uint32_t width = 0, height = 0;
  unsigned char* pixels = read_ppm(argv[2], &width, &height);
  if (!pixels) return 3;

  ft_context* ctx = NULL;
  ft_map* map = NULL;
  ft_localizer* loc = NULL;
  ft_status st = ft_context_create(NULL, 0, &ctx);
  if (st != FT_OK) return fail("ft_context_create", st);
  if ((st = ft_map_load(ctx, argv[1], &map)) != FT_OK) return fail("ft_map_load", st);
  if ((st = ft_localizer_create(ctx, map, NULL, &loc)) != FT_OK)
    return fail("ft_localizer_create", st);
  ft_map_destroy(map); /* the localizer keeps what it needs */

  ft_image image = {pixels, width, height, (size_t)width * 3, FT_PIXELS_RGB8};
  ft_pose pose;
  if ((st = ft_localize(loc, &image, &k, &pose)) != FT_OK) return fail("ft_localize", st);
  printf("device %s\n", ft_context_device_name(ctx));
  printf("success %d inliers %u head %u\n", pose.success, pose.inliers, pose.head);
  printf("camera_to_world");
  for (int i = 0; i < 16; ++i) printf(" %.17g", pose.camera_to_world[i]);
  printf("\nms backbone %.1f head %.1f ransac %.1f\n", pose.ms_backbone, pose.ms_head, pose.ms_ransac);

  ft_localizer_destroy(loc);
  ft_context_destroy(ctx);
  free(pixels);
  return pose.success ? 0 : 1;
}
