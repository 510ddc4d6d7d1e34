#include "io/nvm_model.h"

#include <algorithm>
#include <cstdint>

#include "common/error.h"
#include "storage/text_lines.h"

namespace focustune::io {

namespace {

struct FixedK {
  bool given = false;
  geometry::Intrinsics K;
};

FixedK read_header(storage::TextLines& lines) {
  if (!lines.next_data()) focustune::fail(ErrorCode::Format, lines.path() + ": the file is empty, expected 'NVM_V3'");
  storage::Fields f(lines);
  const std::string_view magic = f.token("NVM_V3");
  if (magic != "NVM_V3") {
    if (magic.substr(0, 6) == "NVM_V3") lines.fail("unsupported NVM variant '" + std::string(magic) + "'");
    lines.fail("expected 'NVM_V3', found '" + std::string(magic.substr(0, 40)) + "'");
  }
  FixedK k;
  if (f.at_end()) return k;
  if (f.token("FixedK") != "FixedK") lines.fail("expected nothing or 'FixedK fx cx fy cy' after NVM_V3");
  k.given = true;
  k.K.fx = f.number("FixedK fx");
  k.K.cx = f.number("FixedK cx");
  k.K.fy = f.number("FixedK fy");
  k.K.cy = f.number("FixedK cy");
  if (!f.at_end()) f.number("FixedK radial distortion");
  f.expect_end("FixedK fx cx fy cy r");
  return k;
}

// A line holding only a count; `false` at the end of the file.
bool read_count_line(storage::TextLines& lines, const char* what, uint64_t& n) {
  if (!lines.next_data()) return false;
  storage::Fields f(lines);
  n = f.count(what);
  if (!f.at_end())
    lines.fail(std::string("expected ") + what + " alone on the line, found more fields (is the previous count right?)");
  return true;
}

// Fails with a hint when a record line is a lone number: the count before it is likely wrong.
void check_not_a_count(storage::TextLines& lines, const std::string& record) {
  storage::Fields f(lines);
  f.token(record.c_str());
  if (f.at_end()) lines.fail("expected " + record + ", found a line with one field (is the count before it right?)");
}

void read_camera(storage::TextLines& lines, const FixedK& fixed, scene::SfmModel& model, size_t index, size_t n) {
  const std::string record = "camera " + std::to_string(index + 1) + " of " + std::to_string(n);
  if (!lines.next_data())
    focustune::fail(ErrorCode::Format, lines.path() + ":" + std::to_string(lines.line_number()) + ": the file ends before " + record);
  check_not_a_count(lines, record);
  storage::Fields f(lines);
  scene::SfmImage im;
  im.name = std::string(f.token("the image name"));
  const double focal = f.number("the focal length");
  if (!(focal > 0)) lines.fail("focal length " + std::to_string(focal) + " is not positive");
  Eigen::Vector4d q;
  for (int i = 0; i < 4; ++i) q[i] = f.number("a quaternion value (qw qx qy qz)");
  Eigen::Vector3d c;
  for (int i = 0; i < 3; ++i) c[i] = f.number("a camera centre coordinate (cx cy cz)");
  const double radial = f.number("the radial distortion");
  const int64_t zero = f.integer("the trailing 0");
  if (zero != 0) lines.fail("expected the camera line to end with 0, found " + std::to_string(zero));
  f.expect_end("the camera line's trailing 0");
  if (const std::string problem = scene::quaternion_norm_problem(q); !problem.empty()) lines.fail(problem);
  im.camera_to_world = scene::pose_from_rotation_and_centre(q, c);
  im.camera = static_cast<int32_t>(model.cameras.size());
  im.source_id = static_cast<int64_t>(index);

  scene::SfmCamera cam;
  cam.model = "NVM";
  cam.params = {focal, radial};
  if (fixed.given) {
    cam.K = fixed.K;
  } else {
    cam.K = {focal, focal, 0, 0};
    cam.principal_point_known = false;
  }
  model.cameras.push_back(std::move(cam));
  model.images.push_back(std::move(im));
}

void read_point(storage::TextLines& lines, scene::SfmModel& model, size_t index, size_t n) {
  const std::string record = "point " + std::to_string(index + 1) + " of " + std::to_string(n);
  if (!lines.next_data())
    focustune::fail(ErrorCode::Format, lines.path() + ":" + std::to_string(lines.line_number()) + ": the file ends before " + record);
  check_not_a_count(lines, record);
  storage::Fields f(lines);
  Eigen::Vector3d x;
  for (int i = 0; i < 3; ++i) x[i] = f.number("a point coordinate (x y z)");
  for (int i = 0; i < 3; ++i) {
    const int64_t v = f.integer("a colour value (r g b)");
    if (v < 0 || v > 255) lines.fail("colour value " + std::to_string(v) + " is outside 0..255");
  }
  const uint64_t m = f.count("the number of measurements");
  const uint32_t point = static_cast<uint32_t>(model.points.size());
  for (uint64_t k = 0; k < m; ++k) {
    const int64_t image = f.integer("a measurement's image index");
    f.integer("a measurement's feature index");
    const double u = f.number("a measurement's u");
    const double v = f.number("a measurement's v");
    if (image < 0 || static_cast<uint64_t>(image) >= model.images.size())
      lines.fail("measurement " + std::to_string(k + 1) + " refers to image " + std::to_string(image) +
                 ", the model has " + std::to_string(model.images.size()));
    scene::SfmImage& im = model.images[static_cast<size_t>(image)];
    const geometry::Intrinsics& K = model.cameras[static_cast<size_t>(im.camera)].K;
    im.observed_points.push_back(point);
    im.observed_xy.emplace_back(u + K.cx, v + K.cy);
  }
  if (!f.at_end())
    lines.fail("the line has more fields than its " + std::to_string(m) + " measurements (is the count right?)");
  model.points.push_back(x);
}

}  // namespace

// The counts are the file's claims: reserve no more than this up front (a damaged count would
// otherwise allocate gigabytes, or throw std::length_error, before the records are read).
constexpr uint64_t kMaxReserve = 1 << 16;

std::vector<scene::SfmModel> read_nvm(const std::string& path) {
  storage::TextLines lines(path);
  const FixedK fixed = read_header(lines);
  std::vector<scene::SfmModel> models;
  for (;;) {
    uint64_t n_cameras = 0;
    if (!read_count_line(lines, "the number of cameras", n_cameras) || n_cameras == 0) break;
    scene::SfmModel model;
    model.path = path;
    model.images.reserve(std::min<uint64_t>(n_cameras, kMaxReserve));
    for (uint64_t i = 0; i < n_cameras; ++i) read_camera(lines, fixed, model, i, n_cameras);
    uint64_t n_points = 0;
    if (!read_count_line(lines, "the number of points", n_points))
      focustune::fail(ErrorCode::Format, lines.where() + ": the file ends after model " +
                                             std::to_string(models.size() + 1) + "'s cameras, expected the number of points");
    model.points.reserve(std::min<uint64_t>(n_points, kMaxReserve));
    for (uint64_t i = 0; i < n_points; ++i) read_point(lines, model, i, n_points);
    models.push_back(std::move(model));
  }
  if (models.empty()) focustune::fail(ErrorCode::Format, path + ": the file holds no model (no cameras)");
  return models;
}

}  // namespace focustune::io
