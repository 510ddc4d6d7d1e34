#include "image/image.h"

#include <string>

#include "common/error.h"

namespace focustune::image {

RgbaImage image_from_pixels(const uint8_t* data, uint32_t width, uint32_t height, uint32_t channels,
                            size_t stride_bytes) {
  if (!data) fail(ErrorCode::InvalidArgument, "image: null pixel pointer");
  if (width == 0 || height == 0) fail(ErrorCode::InvalidArgument, "image: zero width or height");
  if (channels != 1 && channels != 3 && channels != 4)
    fail(ErrorCode::InvalidArgument, "image: " + std::to_string(channels) + " channels (expected 1, 3 or 4)");
  if (stride_bytes < size_t(width) * channels)
    fail(ErrorCode::InvalidArgument, "image: row stride " + std::to_string(stride_bytes) + " is smaller than " +
                                         std::to_string(size_t(width) * channels) + " bytes per row");
  RgbaImage img;
  img.width = width;
  img.height = height;
  img.pixels.resize(size_t(width) * height);
  uint64_t sum = 0;
  for (uint32_t y = 0; y < height; ++y) {
    const uint8_t* row = data + y * stride_bytes;
    for (uint32_t x = 0; x < width; ++x) {
      const uint8_t* p = row + size_t(x) * channels;
      const uint32_t r = p[0], g = channels >= 3 ? p[1] : p[0], b = channels >= 3 ? p[2] : p[0];
      const uint32_t a = channels == 4 ? p[3] : 255u;
      img.pixels[size_t(y) * width + x] = r | (g << 8) | (b << 16) | (a << 24);
      sum += r + g + b;
    }
  }
  img.mean_gray = double(sum) / (3.0 * 255.0 * double(img.pixels.size()));
  return img;
}

}  // namespace focustune::image
