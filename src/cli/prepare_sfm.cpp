#include "cli/prepare_sfm.h"

#include <limits>
#include <unordered_map>

#include "common/error.h"
#include "image/image.h"
#include "io/image_file.h"
#include "storage/text_lines.h"

namespace focustune::cli {

scene::SfmModel sfm_for_frames(const scene::SfmModel& model, const std::vector<int32_t>& model_image_of_frame,
                            const scene::Dataset& frames) {
  if (model_image_of_frame.size() != frames.frames.size())
    fail(ErrorCode::Internal, "sfm_for_frames: match and frames differ in size");
  scene::SfmModel out;
  out.path = model.path;
  constexpr uint32_t kUnused = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> new_point(model.points.size(), kUnused);
  std::vector<int32_t> new_camera(model.cameras.size(), -1);
  for (size_t f = 0; f < frames.frames.size(); ++f) {
    const int32_t i = model_image_of_frame[f];
    if (i < 0 || static_cast<size_t>(i) >= model.images.size())
      fail(ErrorCode::InvalidArgument, "frame '" + frames.frames[f].name + "' has no image in SfM model '" + model.path + "'");
    const scene::SfmImage& src = model.images[static_cast<size_t>(i)];
    scene::SfmImage im;
    im.name = frames.frames[f].name;
    im.camera_to_world = frames.frames[f].camera_to_world;
    im.source_id = src.source_id;
    int32_t& cam = new_camera.at(static_cast<size_t>(src.camera));
    if (cam < 0) {
      cam = static_cast<int32_t>(out.cameras.size());
      out.cameras.push_back(model.cameras[static_cast<size_t>(src.camera)]);
    }
    im.camera = cam;
    for (size_t k = 0; k < src.observed_points.size(); ++k) {
      uint32_t& p = new_point.at(src.observed_points[k]);
      if (p == kUnused) {
        p = static_cast<uint32_t>(out.points.size());
        out.points.push_back(model.points[src.observed_points[k]]);
      }
      im.observed_points.push_back(p);
      im.observed_xy.push_back(src.observed_xy[k]);
    }
    out.images.push_back(std::move(im));
  }
  return out;
}

scene::SfmModel drop_short_tracks(const scene::SfmModel& model, size_t min_views) {
  constexpr uint32_t kUnused = std::numeric_limits<uint32_t>::max();
  std::vector<uint32_t> views(model.points.size(), 0), last_image(model.points.size(), kUnused);
  for (size_t i = 0; i < model.images.size(); ++i)
    for (uint32_t p : model.images[i].observed_points)
      if (last_image.at(p) != i) {
        last_image[p] = static_cast<uint32_t>(i);
        ++views[p];
      }
  scene::SfmModel out = model;
  out.points.clear();
  std::vector<uint32_t> new_point(model.points.size(), kUnused);
  for (size_t p = 0; p < model.points.size(); ++p)
    if (views[p] >= min_views) {
      new_point[p] = static_cast<uint32_t>(out.points.size());
      out.points.push_back(model.points[p]);
    }
  for (scene::SfmImage& im : out.images) {
    std::vector<uint32_t> points;
    std::vector<Eigen::Vector2d> xy;
    for (size_t k = 0; k < im.observed_points.size(); ++k)
      if (const uint32_t p = new_point[im.observed_points[k]]; p != kUnused) {
        points.push_back(p);
        xy.push_back(im.observed_xy[k]);
      }
    im.observed_points = std::move(points);
    im.observed_xy = std::move(xy);
  }
  return out;
}

scene::SfmModel known_poses_model(const scene::Dataset& frames) {
  scene::SfmModel m;
  m.path = frames.root;
  for (const scene::Frame& f : frames.frames) {
    // The image size is only in the file; the principal point of a focal-only frame is its centre.
    const image::RgbaImage img = io::load_image(f.image_path);
    scene::SfmCamera cam;
    cam.width = img.width;
    cam.height = img.height;
    cam.K = f.intrinsics(img.width, img.height);
    cam.model = "PINHOLE";
    cam.params = {cam.K.fx, cam.K.fy, cam.K.cx, cam.K.cy};
    scene::SfmImage im;
    im.name = f.name;
    im.camera_to_world = f.camera_to_world;
    im.camera = static_cast<int32_t>(m.cameras.size());
    m.cameras.push_back(std::move(cam));
    m.images.push_back(std::move(im));
  }
  return m;
}

std::vector<uint32_t> read_image_ids(const std::string& path, const scene::Dataset& frames) {
  std::unordered_map<std::string, size_t> frame_of;
  for (size_t f = 0; f < frames.frames.size(); ++f) frame_of.emplace(frames.frames[f].name, f);
  std::vector<uint32_t> ids(frames.frames.size(), 0);
  std::unordered_map<uint64_t, size_t> line_of_id;
  std::unordered_map<std::string, size_t> line_of_name;
  storage::TextLines lines(path);
  while (lines.next_data()) {
    storage::Fields f(lines);
    const uint64_t id = f.count("IMAGE_ID");
    if (id == 0 || id > std::numeric_limits<uint32_t>::max()) lines.fail("IMAGE_ID " + std::to_string(id) + " is out of range");
    const std::string name(f.rest());
    if (name.empty()) lines.fail("the line ends after IMAGE_ID, expected NAME");
    if (const auto [it, fresh] = line_of_id.emplace(id, lines.line_number()); !fresh)
      lines.fail("IMAGE_ID " + std::to_string(id) + " is given twice (first on line " + std::to_string(it->second) + ")");
    if (const auto [it, fresh] = line_of_name.emplace(name, lines.line_number()); !fresh)
      lines.fail("'" + name + "' is given twice (first on line " + std::to_string(it->second) + ")");
    const auto fr = frame_of.find(name);
    if (fr != frame_of.end()) ids[fr->second] = static_cast<uint32_t>(id);
  }
  for (size_t f = 0; f < ids.size(); ++f)
    if (!ids[f])
      fail(ErrorCode::InvalidArgument, path + ": no id for frame '" + frames.frames[f].name + "' of '" + frames.root +
                                           "' (is it the database of these images?)");
  return ids;
}

}  // namespace focustune::cli
