#include "debug/png_file.h"

#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "common/error.h"
#include "storage/atomic_file.h"

namespace focustune::debug {

void write_png(const std::string& path, const cv::Mat& picture) {
  std::vector<uchar> bytes;
  if (!cv::imencode(".png", picture, bytes)) fail(ErrorCode::Io, "debug: cannot encode " + path + " as PNG");
  storage::write_file_atomically(path, bytes.data(), bytes.size());
}

cv::Mat bgr_picture(const image::RgbaImage& img) {
  cv::Mat out(int(img.height), int(img.width), CV_8UC3);
  for (uint32_t y = 0; y < img.height; ++y)
    for (uint32_t x = 0; x < img.width; ++x) {
      const uint32_t p = img.pixels[size_t(y) * img.width + x];
      out.at<cv::Vec3b>(int(y), int(x)) = cv::Vec3b(uchar(p >> 16), uchar(p >> 8), uchar(p));
    }
  return out;
}

}  // namespace focustune::debug
