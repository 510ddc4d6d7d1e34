#include "cpu_reference/focus_mask.h"

#include <cmath>

namespace focustune::cpu_reference {

MaskResult focus_mask(const std::vector<Eigen::Vector3d>& seeds, const mapping::CameraView& v, double radius,
                      const std::vector<float>& validity, mapping::SamplingMode sampling, double tol) {
  const uint32_t cx_n = v.cells_x(), cy_n = v.cells_y(), cells = cx_n * cy_n;
  MaskResult out;
  out.mask.assign(cells, 0);
  out.ambiguous.assign(cells, 0);
  Eigen::Matrix<double, 3, 4> m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 4; ++j) m(i, j) = double(float(v.camera_from_world(i, j)));
  const double fx = float(v.K.fx), fy = float(v.K.fy), ppx = float(v.K.cx), ppy = float(v.K.cy);
  const double r = double(float(std::min(radius, 1e7)));

  // Per seed: its projection and whether it counts (2 = surely, 1 = depends on rounding, 0 = no).
  struct Projected {
    double u, v;
    int keep;
  };
  std::vector<Projected> proj;
  if (sampling == mapping::SamplingMode::Focus)
    for (const Eigen::Vector3d& p : seeds) {
      const Eigen::Vector4d x(double(float(p.x())), double(float(p.y())), double(float(p.z())), 1.0);
      const Eigen::Vector3d c = m * x;
      if (c.z() <= -1e-6) continue;
      const double u = fx * (c.x() / c.z()) + ppx, vv = fy * (c.y() / c.z()) + ppy;
      if (!(u > -tol && u < v.width + tol && vv > -tol && vv < v.height + tol)) continue;
      const bool sure = c.z() > 1e-6 && u >= tol && u < v.width - tol && vv >= tol && vv < v.height - tol;
      proj.push_back({u, vv, sure ? 2 : 1});
    }
  for (uint32_t y = 0; y < cy_n; ++y)
    for (uint32_t x = 0; x < cx_n; ++x) {
      const uint32_t c = y * cx_n + x;
      const uint32_t px = 8 * x + 4, py = 8 * y + 4;
      const bool valid = px < v.width && py < v.height && validity.at(size_t(py) * v.width + px) > 0.5f;
      if (!valid) continue;
      if (sampling == mapping::SamplingMode::Uniform) {
        out.mask[c] = 1;
        continue;
      }
      bool sure = false, maybe = false;
      for (const Projected& q : proj) {
        const double d = std::hypot(px - q.u, py - q.v);
        if (d > r + tol) continue;
        if (d <= r - tol && q.keep == 2) {
          sure = true;
          break;
        }
        maybe = true;
      }
      out.mask[c] = sure ? 1 : 0;
      if (!sure && maybe) {
        out.ambiguous[c] = 1;
        ++out.ambiguous_cells;
      }
    }
  return out;
}

std::vector<Eigen::Vector3d> seed_points(const scene::SfmModel& model, mapping::SeedMode mode, int64_t image) {
  if (mode == mapping::SeedMode::AllVisible) return model.points;
  std::vector<Eigen::Vector3d> s;
  for (uint32_t i : model.images.at(size_t(image)).observed_points) s.push_back(model.points.at(i));
  return s;
}

}  // namespace focustune::cpu_reference
