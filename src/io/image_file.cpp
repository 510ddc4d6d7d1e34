#include "io/image_file.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <fstream>

#include "common/error.h"

namespace focustune::io {

namespace {

// The one place a file is decoded: missing, corrupt and empty files are named errors.
cv::Mat decode_file(const std::string& path, int flags) {
  {
    std::ifstream f(path, std::ios::binary);
    if (!f) fail(ErrorCode::Io, "cannot open image '" + path + "'");
  }
  cv::Mat m;
  try {
    m = cv::imread(path, flags);
  } catch (const cv::Exception& e) {
    fail(ErrorCode::Format, "image '" + path + "' does not decode: " + e.what());
  }
  if (m.empty()) fail(ErrorCode::Format, "image '" + path + "' does not decode (corrupt or unsupported format)");
  if (m.cols <= 0 || m.rows <= 0) fail(ErrorCode::Format, "image '" + path + "' has zero size");
  return m;
}

}  // namespace

image::RgbaImage load_image(const std::string& path) {
  const cv::Mat bgr = decode_file(path, cv::IMREAD_COLOR);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  return image::image_from_pixels(rgb.data, uint32_t(rgb.cols), uint32_t(rgb.rows), 3, rgb.step[0]);
}

void check_image_decodes(const std::string& path) {
  // JPEG decodes at 1/8 scale in a fraction of the time and still reads the whole stream.
  decode_file(path, cv::IMREAD_REDUCED_GRAYSCALE_8);
}

}  // namespace focustune::io
