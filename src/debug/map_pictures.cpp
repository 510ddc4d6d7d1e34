#include "debug/map_pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgproc.hpp>

#include "common/error.h"
#include "debug/debug_dir.h"
#include "debug/png_file.h"
#include "debug/svg_plot.h"
#include "storage/atomic_file.h"

namespace focustune::debug {

std::string mask_picture_path(const std::string& debug_dir, uint64_t visit, const std::string& frame_name) {
  char prefix[32];
  std::snprintf(prefix, sizeof prefix, "visit%04llu_", static_cast<unsigned long long>(visit));
  return debug_dir + "/masks/" + prefix + picture_stem(frame_name) + ".png";
}

void write_mask_picture(const std::string& path, const records::VisitPicture& p) {
  const size_t px = size_t(p.width) * p.height;
  const uint32_t cells_y = (p.height + 7) / 8;
  if (p.gray.size() != px || p.validity.size() != px || p.cells_x != (p.width + 7) / 8 ||
      p.mask.size() != size_t(p.cells_x) * cells_y)
    fail(ErrorCode::Internal, "debug: the mask picture " + path + " got buffers of the wrong size");
  const double scale = p.conversion.scale != 0 ? p.conversion.scale : 1.0;
  cv::Mat out(int(p.height), int(p.width), CV_8UC3);
  for (uint32_t y = 0; y < p.height; ++y)
    for (uint32_t x = 0; x < p.width; ++x) {
      const size_t i = size_t(y) * p.width + x;
      // Undo the normalisation: the picture shows the gray image's own brightness.
      const double g = p.validity[i] > 0.5 ? p.gray[i] / scale + p.conversion.offset : 0.0;
      const double v = std::clamp(g, 0.0, 1.0) * 255.0;
      const bool allowed = p.mask[size_t(y / 8) * p.cells_x + x / 8] != 0;
      // Tint: 55% gray + 45% green keeps the texture visible and G > R = B everywhere in the cell.
      out.at<cv::Vec3b>(int(y), int(x)) = allowed ? cv::Vec3b(uchar(std::lround(0.55 * v)),
                                                              uchar(std::lround(0.55 * v + 0.45 * 255)),
                                                              uchar(std::lround(0.55 * v)))
                                                  : cv::Vec3b(uchar(std::lround(v)), uchar(std::lround(v)),
                                                              uchar(std::lround(v)));
    }
  // Radius 2 at the centre (8x + 4, 8y + 4) stays inside the 8x8 cell: one dot per sampled cell.
  for (uint32_t c : p.sampled) {
    const cv::Point centre(int(8 * (c % p.cells_x) + 4), int(8 * (c / p.cells_x) + 4));
    cv::circle(out, centre, 2, cv::Scalar(0, 0, 255), cv::FILLED, cv::LINE_8);
  }
  write_png(path, out);
}

void write_training_curve(const std::string& path, const std::vector<records::TrainingRow>& rows) {
  const size_t n = rows.size();
  Plot plot;
  plot.title = "Training: " + std::to_string(n) + " iterations";
  plot.x = {"iteration", 0, double(std::max<size_t>(n, 1))};
  double max_loss = 0;
  for (const records::TrainingRow& r : rows)
    if (std::isfinite(r.loss)) max_loss = std::max(max_loss, r.loss);
  plot.y = {"batch loss", 0, max_loss > 0 ? max_loss * 1.05 : 1.0};
  plot.y_right = PlotAxis{"valid share", 0, 1};
  PlotSeries l{"loss", "#1f77b4", {}, {}, false}, v{"valid share", "#d62728", {}, {}, true};
  for (size_t i : thin_indices(n, 2000)) {
    l.x.push_back(double(i + 1));
    l.y.push_back(rows[i].loss);
    v.x.push_back(double(i + 1));
    v.y.push_back(rows[i].valid);
  }
  plot.series = {l, v};
  storage::write_file_atomically(path, svg_document({plot}));
}

void write_training_table(const std::string& path, const std::vector<records::TrainingRow>& rows) {
  std::string text = "head\titeration\tlr\tloss\tvalid\n";
  char line[160];
  for (const records::TrainingRow& r : rows) {
    std::snprintf(line, sizeof line, "%u\t%llu\t%.6g\t%.9g\t%.6f\n", r.head, static_cast<unsigned long long>(r.iteration),
                  r.lr, r.loss, r.valid);
    text += line;
  }
  storage::write_file_atomically(path, text);
}

}  // namespace focustune::debug
