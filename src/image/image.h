#pragma once
// A decoded image in host memory: 8-bit RGBA, one uint32 per pixel (R in the low byte), the layout
// the warp kernel (nn/ops/image_warp.h) reads. Files become one through io/image_file.h, the one
// image loader; pixels in memory (the C API) through image_from_pixels.
#include <cstddef>
#include <cstdint>
#include <vector>

namespace focustune::image {

struct RgbaImage {
  uint32_t width = 0, height = 0;
  std::vector<uint32_t> pixels;  // row-major, R | G << 8 | B << 16 | A << 24
  double mean_gray = 0.0;        // mean of (R+G+B)/3 in [0,1], the contrast-jitter pivot
};

// From interleaved 8-bit pixels with 1 (gray), 3 (RGB) or 4 (RGBA) channels and a row stride in
// bytes: the C API and tests hand images over this way.
RgbaImage image_from_pixels(const uint8_t* data, uint32_t width, uint32_t height, uint32_t channels,
                            size_t stride_bytes);

}  // namespace focustune::image
