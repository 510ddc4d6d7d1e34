#include "io/sfm_match.h"

#include <unordered_map>

#include "common/error.h"

namespace focustune::io {

namespace {

std::string normalised(std::string s) {
  for (char& c : s)
    if (c == '\\') c = '/';
  while (s.rfind("./", 0) == 0) s.erase(0, 2);
  return s;
}

std::string strip_extension(const std::string& path) {
  const size_t slash = path.rfind('/');
  const size_t dot = path.rfind('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash) || dot == slash + 1) return path;
  return path.substr(0, dot);
}

std::string basename(const std::string& path) {
  const size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// key -> index, or -1 when the key occurs more than once.
std::unordered_map<std::string, int64_t> unique_index(const std::vector<std::string>& keys) {
  std::unordered_map<std::string, int64_t> m;
  m.reserve(keys.size() * 2);
  for (size_t i = 0; i < keys.size(); ++i) {
    const auto [it, fresh] = m.emplace(keys[i], static_cast<int64_t>(i));
    if (!fresh) it->second = -1;
  }
  return m;
}

template <typename F>
std::vector<std::string> keys_of(const std::vector<std::string>& names, F key) {
  std::vector<std::string> out;
  out.reserve(names.size());
  for (const std::string& n : names) out.push_back(key(n));
  return out;
}

}  // namespace

SfmMatch match_frames_to_sfm(const scene::Dataset& dataset, const scene::SfmModel& model, size_t min_matched) {
  std::vector<std::string> frames, images;
  frames.reserve(dataset.frames.size());
  for (const scene::Frame& f : dataset.frames) frames.push_back(normalised(f.name));
  images.reserve(model.images.size());
  for (const scene::SfmImage& im : model.images) images.push_back(normalised(im.name));

  SfmMatch m;
  m.model_image_of_frame.assign(frames.size(), -1);
  std::vector<bool> taken(images.size(), false);

  auto tier = [&](auto key, size_t& counter) {
    const std::vector<std::string> fk = keys_of(frames, key), ik = keys_of(images, key);
    const auto frame_index = unique_index(fk);
    const auto image_index = unique_index(ik);
    for (size_t f = 0; f < frames.size(); ++f) {
      if (m.model_image_of_frame[f] >= 0) continue;
      if (frame_index.at(fk[f]) < 0) continue;  // ambiguous among the frames
      const auto it = image_index.find(fk[f]);
      if (it == image_index.end() || it->second < 0 || taken[static_cast<size_t>(it->second)]) continue;
      m.model_image_of_frame[f] = static_cast<int32_t>(it->second);
      taken[static_cast<size_t>(it->second)] = true;
      ++counter;
      ++m.matched;
    }
  };
  tier([](const std::string& s) { return s; }, m.by_exact_path);
  tier([](const std::string& s) { return strip_extension(s); }, m.by_path_stem);
  tier([](const std::string& s) { return basename(s); }, m.by_basename);
  tier([](const std::string& s) { return strip_extension(basename(s)); }, m.by_basename_stem);

  if (m.matched < min_matched) {
    std::string msg = "matched " + std::to_string(m.matched) + " of " + std::to_string(frames.size()) +
                      " dataset frames (dataset '" + dataset.root + "') to the " + std::to_string(images.size()) +
                      " images of SfM model '" + model.path + "', need at least " + std::to_string(min_matched);
    for (size_t f = 0; f < frames.size(); ++f)
      if (m.model_image_of_frame[f] < 0) {
        msg += "; e.g. frame '" + frames[f] + "'";
        break;
      }
    for (size_t i = 0; i < images.size(); ++i)
      if (!taken[i]) {
        msg += ", model image '" + images[i] + "'";
        break;
      }
    fail(ErrorCode::InvalidArgument, msg);
  }
  return m;
}

void intrinsics_from_sfm(scene::Dataset& dataset, const scene::SfmModel& model, const SfmMatch& match, double focal_scale) {
  if (match.model_image_of_frame.size() != dataset.frames.size())
    fail(ErrorCode::InvalidArgument, "intrinsics_from_sfm: the match has " +
                                         std::to_string(match.model_image_of_frame.size()) + " frames, the dataset " +
                                         std::to_string(dataset.frames.size()));
  if (!(focal_scale > 0)) fail(ErrorCode::InvalidArgument, "intrinsics_from_sfm: focal_scale must be positive");
  for (size_t f = 0; f < dataset.frames.size(); ++f) {
    scene::Frame& fr = dataset.frames[f];
    const int32_t i = match.model_image_of_frame[f];
    if (i < 0 || static_cast<size_t>(i) >= model.images.size())
      fail(ErrorCode::InvalidArgument, "intrinsics_from_sfm: frame '" + fr.name + "' has no image in SfM model '" +
                                           model.path + "'");
    const scene::SfmImage& im = model.images[static_cast<size_t>(i)];
    if (im.camera < 0 || static_cast<size_t>(im.camera) >= model.cameras.size())
      fail(ErrorCode::InvalidArgument, "intrinsics_from_sfm: model image '" + im.name + "' has no camera");
    const scene::SfmCamera& cam = model.cameras[static_cast<size_t>(im.camera)];
    fr.K = {cam.K.fx * focal_scale, cam.K.fy * focal_scale, 0, 0};
    fr.principal_point_is_centre = !cam.principal_point_known;
    if (cam.principal_point_known) {
      fr.K.cx = cam.K.cx * focal_scale;
      fr.K.cy = cam.K.cy * focal_scale;
    }
  }
}

}  // namespace focustune::io
