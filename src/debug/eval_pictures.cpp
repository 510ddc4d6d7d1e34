#include "debug/eval_pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "common/statistics.h"
#include "debug/cell_reprojection.h"
#include "debug/debug_dir.h"
#include "debug/png_file.h"
#include "debug/svg_plot.h"
#include "storage/atomic_file.h"

namespace focustune::debug {
namespace {

// The cumulative share as a step curve over [0, x_max]: up by 1/n at each error.
PlotSeries cumulative(std::vector<double> errors, double x_max, const std::string& label, const std::string& colour) {
  PlotSeries s{label, colour, {0.0}, {0.0}, false};
  std::sort(errors.begin(), errors.end());
  const double n = double(errors.size());
  size_t below = 0;
  for (double e : errors) {
    if (!(e <= x_max)) break;
    s.x.push_back(e);
    s.y.push_back(double(below) / n);
    ++below;
    s.x.push_back(e);
    s.y.push_back(double(below) / n);
  }
  s.x.push_back(x_max);
  s.y.push_back(double(below) / n);
  return s;
}

// The x range: up to the largest finite error, within [floor, cap]: a good map's curve would
// otherwise hug the axis, a bad one's disappear off the right.
double x_range(const std::vector<double>& errors, double floor, double cap) {
  double m = 0;
  for (double e : errors)
    if (std::isfinite(e)) m = std::max(m, e);
  return std::clamp(m * 1.05, floor, cap);
}

Plot error_plot(const std::vector<double>& errors, const std::string& what, const std::string& unit, double floor,
                double cap, const std::string& colour) {
  char title[96];
  std::snprintf(title, sizeof title, "%s error: median %.2f %s", what.c_str(), median(errors), unit.c_str());
  Plot p;
  p.title = title;
  p.x = {what + " error (" + unit + ")", 0, x_range(errors, floor, cap)};
  p.y = {"share of frames with error <= x", 0, 1};
  p.series = {cumulative(errors, p.x.max, what, colour)};
  return p;
}

// White lines on black in the top left corner, scaled to fit the width (at most 0.6 scale).
void draw_label(cv::Mat& out, const std::vector<std::string>& lines) {
  int baseline = 0, widest = 1;
  for (const std::string& l : lines)
    widest = std::max(widest, cv::getTextSize(l, cv::FONT_HERSHEY_SIMPLEX, 1.0, 1, &baseline).width);
  const double font = std::min(0.6, 0.95 * out.cols / widest);
  const cv::Size line = cv::getTextSize("Ag", cv::FONT_HERSHEY_SIMPLEX, font, 1, &baseline);
  const int step = line.height + baseline + 4;
  const cv::Rect box(0, 0, std::min(int(font * widest) + 8, out.cols),
                     std::min(step * int(lines.size()) + 4, out.rows));
  cv::rectangle(out, box, cv::Scalar(0, 0, 0), cv::FILLED);
  for (size_t i = 0; i < lines.size(); ++i)
    cv::putText(out, lines[i], cv::Point(4, 4 + line.height + step * int(i)), cv::FONT_HERSHEY_SIMPLEX, font,
                cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

}  // namespace

bool wants_query_picture(size_t index, const eval::PoseError& e, size_t written, size_t cap) {
  const bool failed = !(e.translation_m < 0.10 && e.rotation_deg < 5.0);  // as pct_10cm_5deg counts
  return written < cap && (index < kFirstQueryPictures || failed);
}

std::string query_picture_path(const std::string& debug_dir, const std::string& frame_name) {
  return debug_dir + "/queries/" + picture_stem(frame_name) + ".png";
}

void write_query_picture(const std::string& path, const PredictedCells& loc, const image::RgbaImage& img,
                         const geometry::Intrinsics& K, const geometry::Pose& truth, double threshold_px,
                         const std::string& label) {
  cv::Mat out = bgr_picture(img);
  // Dots well inside the cell spacing in the source image, so the image shows between them.
  const double spacing = loc.height ? 8.0 * double(img.height) / double(loc.height) : 8.0;
  const int radius = std::max(1, int(spacing / 5));
  const std::vector<CellReprojection> cells = reproject_cells(loc, img.width, img.height, K, truth);
  size_t good = 0;
  for (const CellReprojection& c : cells) {
    const bool inlier = c.error_px <= threshold_px;
    good += inlier;
    cv::circle(out, cv::Point(int(std::floor(c.source_pixel.x())), int(std::floor(c.source_pixel.y()))), radius,
               inlier ? cv::Scalar(0, 200, 0) : cv::Scalar(0, 0, 230), cv::FILLED, cv::LINE_AA);
  }
  char counts[128];
  std::snprintf(counts, sizeof counts, "green: %zu of %zu cells within %g px under the true pose", good, cells.size(),
                threshold_px);
  draw_label(out, {label, counts});
  write_png(path, out);
}

void write_error_curves(const std::string& path, const std::vector<eval::PoseError>& errors) {
  std::vector<double> rot, trans;
  for (const eval::PoseError& e : errors) {
    rot.push_back(e.rotation_deg);
    trans.push_back(100 * e.translation_m);
  }
  storage::write_file_atomically(path, svg_document({error_plot(rot, "rotation", "deg", 1, 30, "#1f77b4"),
                                                error_plot(trans, "translation", "cm", 1, 100, "#d62728")}));
}

}  // namespace focustune::debug
