#include "io/colmap_model.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <unordered_map>

#include "common/error.h"
#include "storage/text_lines.h"

namespace focustune::io {

namespace {

namespace fs = std::filesystem;

struct ModelInfo {
  int id;
  const char* name;
  int params;
  bool single_focal;  // params start "f cx cy" rather than "fx fy cx cy"
};

// COLMAP's camera models (src/colmap/sensor/models.h), by their binary ids.
constexpr ModelInfo kModels[] = {
    {0, "SIMPLE_PINHOLE", 3, true},         {1, "PINHOLE", 4, false},
    {2, "SIMPLE_RADIAL", 4, true},          {3, "RADIAL", 5, true},
    {4, "OPENCV", 8, false},                {5, "OPENCV_FISHEYE", 8, false},
    {6, "FULL_OPENCV", 12, false},          {7, "FOV", 5, false},
    {8, "SIMPLE_RADIAL_FISHEYE", 4, true},  {9, "RADIAL_FISHEYE", 5, true},
    {10, "THIN_PRISM_FISHEYE", 12, false},  {11, "RAD_TAN_THIN_PRISM_FISHEYE", 16, false},
};

const ModelInfo* model_by_name(std::string_view name) {
  for (const ModelInfo& m : kModels)
    if (name == m.name) return &m;
  return nullptr;
}

const ModelInfo* model_by_id(int64_t id) {
  for (const ModelInfo& m : kModels)
    if (id == m.id) return &m;
  return nullptr;
}

std::string known_models() {
  std::string s;
  for (const ModelInfo& m : kModels) s += (s.empty() ? "" : ", ") + std::string(m.name);
  return s;
}

// Where a record was read: a line number (text) or a byte offset (binary), for errors that are
// only found once all three files are read (ids that refer to nothing).
struct Where {
  const std::string* path;
  bool binary;
  size_t at;
  [[noreturn]] void fail(const std::string& message) const {
    focustune::fail(ErrorCode::Format, *path + (binary ? ": byte offset " : ":") + std::to_string(at) + ": " + message);
  }
};

struct RawCamera {
  int64_t id;
  const ModelInfo* model;
  uint64_t width, height;
  std::vector<double> params;
  Where where;
};

struct RawObservation {
  double x, y;
  int64_t point_id;
};

struct RawImage {
  int64_t id;
  Eigen::Vector4d q;
  Eigen::Vector3d t;
  int64_t camera_id;
  std::string name;
  uint64_t num_points2d;
  std::vector<RawObservation> obs;  // those with a 3D point only
  Where where;
};

struct RawPoint {
  int64_t id;
  Eigen::Vector3d xyz;
  std::vector<std::pair<int64_t, uint64_t>> track;  // (image id, point2D index)
  Where where;
};

struct RawModel {
  std::vector<RawCamera> cameras;
  std::vector<RawImage> images;
  std::vector<RawPoint> points;
  std::string cameras_path, images_path, points_path;
};

void check_camera(const RawCamera& c, const std::function<void(const std::string&)>& fail_here) {
  if (c.width == 0 || c.height == 0 || c.width > (1u << 20) || c.height > (1u << 20))
    fail_here("camera " + std::to_string(c.id) + " has size " + std::to_string(c.width) + "x" +
              std::to_string(c.height));
}

// ---- text ----

void read_cameras_txt(const std::string& path, RawModel& m) {
  storage::TextLines lines(path);
  while (lines.next_data()) {
    storage::Fields f(lines);
    RawCamera c;
    c.where = {&m.cameras_path, false, lines.line_number()};
    c.id = f.integer("CAMERA_ID");
    const std::string_view model = f.token("MODEL");
    c.model = model_by_name(model);
    if (!c.model) lines.fail("unknown camera model '" + std::string(model) + "' (known: " + known_models() + ")");
    c.width = f.count("WIDTH");
    c.height = f.count("HEIGHT");
    for (int i = 0; i < c.model->params; ++i) c.params.push_back(f.number("a camera parameter"));
    if (!f.at_end())
      lines.fail(std::string(c.model->name) + " takes " + std::to_string(c.model->params) +
                 " parameters, the line has more");
    check_camera(c, [&](const std::string& msg) { lines.fail(msg); });
    m.cameras.push_back(std::move(c));
  }
}

void read_images_txt(const std::string& path, RawModel& m) {
  storage::TextLines lines(path);
  while (lines.next_data()) {
    storage::Fields f(lines);
    RawImage im;
    im.where = {&m.images_path, false, lines.line_number()};
    im.id = f.integer("IMAGE_ID");
    for (int i = 0; i < 4; ++i) im.q[i] = f.number("a quaternion value (QW QX QY QZ)");
    for (int i = 0; i < 3; ++i) im.t[i] = f.number("a translation value (TX TY TZ)");
    im.camera_id = f.integer("CAMERA_ID");
    im.name = std::string(f.rest());
    if (im.name.empty()) lines.fail("the line ends after CAMERA_ID, expected NAME");
    if (const std::string problem = scene::quaternion_norm_problem(im.q); !problem.empty()) lines.fail(problem);
    // The POINTS2D line follows, possibly empty (an image without keypoints): not next_data().
    if (!lines.next())
      lines.fail("the file ends after image " + std::to_string(im.id) + ", expected its POINTS2D line");
    storage::Fields p(lines);
    uint64_t n = 0;
    while (!p.at_end()) {
      RawObservation o;
      o.x = p.number("POINTS2D x");
      o.y = p.number("POINTS2D y");
      o.point_id = p.integer("POINTS2D POINT3D_ID");
      ++n;
      if (o.point_id >= 0) im.obs.push_back(o);
      else if (o.point_id != -1) lines.fail("POINT3D_ID " + std::to_string(o.point_id) + " is negative but not -1");
    }
    im.num_points2d = n;
    m.images.push_back(std::move(im));
  }
}

void read_points_txt(const std::string& path, RawModel& m) {
  storage::TextLines lines(path);
  while (lines.next_data()) {
    storage::Fields f(lines);
    RawPoint pt;
    pt.where = {&m.points_path, false, lines.line_number()};
    pt.id = f.integer("POINT3D_ID");
    for (int i = 0; i < 3; ++i) pt.xyz[i] = f.number("a coordinate (X Y Z)");
    for (int i = 0; i < 3; ++i) {
      const int64_t c = f.integer("a colour value (R G B)");
      if (c < 0 || c > 255) lines.fail("colour value " + std::to_string(c) + " is outside 0..255");
    }
    f.number("ERROR");
    while (!f.at_end()) {
      const int64_t image = f.integer("TRACK IMAGE_ID");
      const uint64_t idx = f.count("TRACK POINT2D_IDX");
      pt.track.emplace_back(image, idx);
    }
    m.points.push_back(std::move(pt));
  }
}

// ---- binary ----

uint64_t read_count(storage::BinaryReader& r, const char* what, size_t min_bytes_each) {
  const size_t at = r.offset();
  const uint64_t n = r.read<uint64_t>(what);
  // A count the rest of the file cannot hold is a corrupt or truncated file, not a reason to
  // try to allocate terabytes.
  if (min_bytes_each && n > r.remaining() / min_bytes_each)
    r.fail_at(at, std::string(what) + " " + std::to_string(n) + " needs at least " +
                      std::to_string(n * min_bytes_each) + " more bytes, the file has " + std::to_string(r.remaining()));
  return n;
}

void expect_file_end(const storage::BinaryReader& r) {
  if (r.remaining()) r.fail(std::to_string(r.remaining()) + " bytes left after the last record");
}

void read_cameras_bin(const std::string& path, RawModel& m) {
  storage::BinaryReader r(path);
  const uint64_t n = read_count(r, "the number of cameras", 24);
  for (uint64_t i = 0; i < n; ++i) {
    RawCamera c;
    c.where = {&m.cameras_path, true, r.offset()};
    c.id = r.read<int32_t>("CAMERA_ID");
    const size_t model_at = r.offset();
    const int32_t model_id = r.read<int32_t>("the camera model id");
    c.model = model_by_id(model_id);
    if (!c.model) r.fail_at(model_at, "unknown camera model id " + std::to_string(model_id));
    c.width = r.read<uint64_t>("WIDTH");
    c.height = r.read<uint64_t>("HEIGHT");
    for (int k = 0; k < c.model->params; ++k) c.params.push_back(r.read_finite("a camera parameter"));
    check_camera(c, [&](const std::string& msg) { r.fail_at(c.where.at, msg); });
    m.cameras.push_back(std::move(c));
  }
  expect_file_end(r);
}

void read_images_bin(const std::string& path, RawModel& m) {
  storage::BinaryReader r(path);
  const uint64_t n = read_count(r, "the number of images", 73);
  m.images.reserve(n);
  for (uint64_t i = 0; i < n; ++i) {
    RawImage im;
    im.where = {&m.images_path, true, r.offset()};
    im.id = r.read<uint32_t>("IMAGE_ID");
    const size_t q_at = r.offset();
    for (int k = 0; k < 4; ++k) im.q[k] = r.read_finite("a quaternion value");
    for (int k = 0; k < 3; ++k) im.t[k] = r.read_finite("a translation value");
    if (const std::string problem = scene::quaternion_norm_problem(im.q); !problem.empty()) r.fail_at(q_at, problem);
    im.camera_id = r.read<uint32_t>("CAMERA_ID");
    im.name = r.read_cstring("the image name");
    if (im.name.empty()) r.fail("image " + std::to_string(im.id) + " has an empty name");
    im.num_points2d = read_count(r, "the number of 2D points", 24);
    for (uint64_t k = 0; k < im.num_points2d; ++k) {
      double xy[2];
      const size_t at = r.offset();
      r.read_bytes(xy, sizeof xy, "a 2D point");
      const int64_t id = r.read<int64_t>("POINT3D_ID");
      if (!std::isfinite(xy[0]) || !std::isfinite(xy[1])) r.fail_at(at, "2D point is not finite");
      if (id >= 0) im.obs.push_back({xy[0], xy[1], id});
      else if (id != -1) r.fail_at(at + 16, "POINT3D_ID " + std::to_string(id) + " is negative but not -1");
    }
    m.images.push_back(std::move(im));
  }
  expect_file_end(r);
}

void read_points_bin(const std::string& path, RawModel& m) {
  storage::BinaryReader r(path);
  const uint64_t n = read_count(r, "the number of points", 43);
  m.points.reserve(n);
  for (uint64_t i = 0; i < n; ++i) {
    RawPoint pt;
    pt.where = {&m.points_path, true, r.offset()};
    const size_t id_at = r.offset();
    const uint64_t id = r.read<uint64_t>("POINT3D_ID");
    if (id > static_cast<uint64_t>(INT64_MAX)) r.fail_at(id_at, "POINT3D_ID " + std::to_string(id) + " is too large");
    pt.id = static_cast<int64_t>(id);
    for (int k = 0; k < 3; ++k) pt.xyz[k] = r.read_finite("a coordinate");
    uint8_t rgb[3];
    r.read_bytes(rgb, 3, "the colour");
    r.read<double>("ERROR");
    const uint64_t len = read_count(r, "the track length", 8);
    pt.track.resize(len);
    for (uint64_t k = 0; k < len; ++k) {
      pt.track[k].first = r.read<uint32_t>("TRACK IMAGE_ID");
      pt.track[k].second = r.read<uint32_t>("TRACK POINT2D_IDX");
    }
    m.points.push_back(std::move(pt));
  }
  expect_file_end(r);
}

// ---- assembling ----

template <typename T>
void sort_unique_by_id(std::vector<T>& v, const char* what) {
  std::stable_sort(v.begin(), v.end(), [](const T& a, const T& b) { return a.id < b.id; });
  for (size_t i = 1; i < v.size(); ++i)
    if (v[i].id == v[i - 1].id) v[i].where.fail(std::string(what) + " id " + std::to_string(v[i].id) + " appears twice");
}

template <typename T>
std::unordered_map<int64_t, uint32_t> index_of_id(const std::vector<T>& v) {
  std::unordered_map<int64_t, uint32_t> map;
  map.reserve(v.size() * 2);
  for (size_t i = 0; i < v.size(); ++i) map.emplace(v[i].id, static_cast<uint32_t>(i));
  return map;
}

scene::SfmModel assemble(RawModel& raw, const std::string& path) {
  sort_unique_by_id(raw.cameras, "camera");
  sort_unique_by_id(raw.images, "image");
  sort_unique_by_id(raw.points, "point");
  const auto camera_index = index_of_id(raw.cameras);
  const auto image_index = index_of_id(raw.images);
  const auto point_index = index_of_id(raw.points);

  scene::SfmModel model;
  model.path = path;
  model.cameras.reserve(raw.cameras.size());
  for (const RawCamera& c : raw.cameras) {
    scene::SfmCamera cam;
    cam.width = static_cast<uint32_t>(c.width);
    cam.height = static_cast<uint32_t>(c.height);
    cam.model = c.model->name;
    cam.params = c.params;
    const std::vector<double>& p = c.params;
    if (c.model->single_focal) cam.K = {p[0], p[0], p[1], p[2]};
    else cam.K = {p[0], p[1], p[2], p[3]};
    if (!(cam.K.fx > 0) || !(cam.K.fy > 0)) c.where.fail("camera " + std::to_string(c.id) + " has a focal length <= 0");
    model.cameras.push_back(std::move(cam));
  }

  model.points.reserve(raw.points.size());
  for (const RawPoint& pt : raw.points) model.points.push_back(pt.xyz);

  model.images.reserve(raw.images.size());
  for (RawImage& im : raw.images) {
    scene::SfmImage out;
    out.name = std::move(im.name);
    out.source_id = im.id;
    out.camera_to_world = scene::pose_from_world_to_camera(im.q, im.t);
    const auto cam = camera_index.find(im.camera_id);
    if (cam == camera_index.end())
      im.where.fail("image " + std::to_string(im.id) + " refers to camera " + std::to_string(im.camera_id) +
                    ", which " + raw.cameras_path + " does not have");
    out.camera = static_cast<int32_t>(cam->second);
    out.observed_points.reserve(im.obs.size());
    out.observed_xy.reserve(im.obs.size());
    for (const RawObservation& o : im.obs) {
      const auto p = point_index.find(o.point_id);
      if (p == point_index.end())
        im.where.fail("image " + std::to_string(im.id) + " observes 3D point " + std::to_string(o.point_id) +
                      ", which " + raw.points_path + " does not have");
      out.observed_points.push_back(p->second);
      out.observed_xy.emplace_back(o.x, o.y);
    }
    model.images.push_back(std::move(out));
  }

  for (const RawPoint& pt : raw.points)
    for (const auto& [image_id, idx] : pt.track) {
      const auto im = image_index.find(image_id);
      if (im == image_index.end())
        pt.where.fail("point " + std::to_string(pt.id) + " has a track entry for image " + std::to_string(image_id) +
                      ", which " + raw.images_path + " does not have");
      if (idx >= raw.images[im->second].num_points2d)
        pt.where.fail("point " + std::to_string(pt.id) + " has a track entry for 2D point " + std::to_string(idx) +
                      " of image " + std::to_string(image_id) + ", which has " +
                      std::to_string(raw.images[im->second].num_points2d));
    }
  return model;
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

}  // namespace

int colmap_model_param_count(const std::string& model) {
  const ModelInfo* m = model_by_name(model);
  return m ? m->params : -1;
}

scene::SfmModel read_colmap_model(const std::string& path, ColmapFormat format) {
  std::error_code ec;
  fs::path dir = path;
  if (!fs::is_directory(dir, ec)) {
    if (!is_file(dir)) fail(ErrorCode::Io, "COLMAP model '" + path + "': no such folder or file");
    const std::string ext = dir.extension().string();
    if (format == ColmapFormat::Auto) {
      if (ext == ".bin") format = ColmapFormat::Binary;
      else if (ext == ".txt") format = ColmapFormat::Text;
      else fail(ErrorCode::InvalidArgument, "COLMAP model '" + path + "': expected a folder or a .bin/.txt file");
    }
    dir = dir.parent_path();
    if (dir.empty()) dir = ".";
  }
  const char* names[3] = {"cameras", "images", "points3D"};
  auto all_there = [&](const char* ext) {
    for (const char* n : names)
      if (!is_file(dir / (std::string(n) + ext))) return false;
    return true;
  };
  if (format == ColmapFormat::Auto) format = all_there(".bin") ? ColmapFormat::Binary : ColmapFormat::Text;
  const char* ext = format == ColmapFormat::Binary ? ".bin" : ".txt";
  for (const char* n : names) {
    const fs::path f = dir / (std::string(n) + ext);
    if (!is_file(f))
      fail(ErrorCode::Io, "COLMAP model '" + path + "': '" + f.string() + "' is missing (a model needs cameras" + ext +
                              ", images" + ext + " and points3D" + ext + ")");
  }

  RawModel raw;
  raw.cameras_path = (dir / (std::string("cameras") + ext)).string();
  raw.images_path = (dir / (std::string("images") + ext)).string();
  raw.points_path = (dir / (std::string("points3D") + ext)).string();
  if (format == ColmapFormat::Binary) {
    read_cameras_bin(raw.cameras_path, raw);
    read_images_bin(raw.images_path, raw);
    read_points_bin(raw.points_path, raw);
  } else {
    read_cameras_txt(raw.cameras_path, raw);
    read_images_txt(raw.images_path, raw);
    read_points_txt(raw.points_path, raw);
  }
  return assemble(raw, dir.string());
}

}  // namespace focustune::io
