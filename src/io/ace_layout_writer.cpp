#include "io/ace_layout_writer.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <set>

#include "common/error.h"
#include "io/ace_dataset.h"

namespace focustune::io {

namespace {

namespace fs = std::filesystem;

std::string before_first_dot(const std::string& name) { return name.substr(0, name.find('.')); }

std::string without_extension(const std::string& name) {
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}


std::string calibration_text(const scene::Frame& f) {
  char buf[256];
  if (f.principal_point_is_centre) {
    if (f.K.fx != f.K.fy)
      fail(ErrorCode::InvalidArgument, "ACE split: frame '" + f.name + "' has fx " + std::to_string(f.K.fx) + " != fy " +
                                           std::to_string(f.K.fy) +
                                           " and no principal point; a focal-length file holds one focal");
    std::snprintf(buf, sizeof buf, "%.17g\n", f.K.fx);
  } else {
    std::snprintf(buf, sizeof buf, "%.17g 0 %.17g\n0 %.17g %.17g\n0 0 1\n", f.K.fx, f.K.cx, f.K.fy, f.K.cy);
  }
  return buf;
}

// A plain write: the split is built in a staging folder that is flushed once and renamed into
// place (cli/prepare_output.h); a temporary file and an fsync per pose would make a 7-Scenes
// scene take minutes.
void write_text(const fs::path& p, const std::string& text) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  if (!f) fail(ErrorCode::Io, "cannot write '" + p.string() + "': " + std::strerror(errno));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) fail(ErrorCode::Io, "cannot write '" + p.string() + "': " + std::strerror(ok ? errno : err));
}

void make_dirs(const fs::path& p) {
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) fail(ErrorCode::Io, "cannot create the folder '" + p.string() + "': " + ec.message());
}

void place_image(const scene::Frame& f, const fs::path& target, const fs::path& final_rgb, ImageTransfer how) {
  std::error_code ec;
  const fs::path source = fs::absolute(f.image_path, ec);
  if (ec || !fs::is_regular_file(source, ec))
    fail(ErrorCode::Io, "frame '" + f.name + "': the image '" + f.image_path + "' does not exist");
  switch (how) {
    case ImageTransfer::Copy:
      fs::copy_file(source, target, ec);
      break;
    case ImageTransfer::AbsoluteLink:
      fs::create_symlink(fs::canonical(source), target, ec);
      break;
    case ImageTransfer::RelativeLink: {
      // Relative to where the link will be read from, not to the staging folder it is made in.
      const fs::path rel = fs::relative(source, final_rgb, ec);
      if (!ec) fs::create_symlink(rel, target, ec);
      break;
    }
  }
  if (ec) fail(ErrorCode::Io, "cannot place '" + source.string() + "' as '" + target.string() + "': " + ec.message());
}

}  // namespace

std::string flatten_frame_name(const std::string& relative_path, char separator) {
  std::string s = relative_path;
  for (char& c : s)
    if (c == '\\') c = '/';
  while (s.rfind("./", 0) == 0) s.erase(0, 2);
  for (char& c : s)
    if (c == '/') c = separator;
  return s;
}

void write_ace_split(const scene::Dataset& dataset, const std::string& dir, const std::string& final_dir, ImageTransfer images) {
  if (dataset.frames.empty()) fail(ErrorCode::InvalidArgument, "ACE split '" + final_dir + "': no frames to write");
  // The file keys read_ace_split will look for: the name up to its first '.' when that tells the
  // frames apart, else the name without its extension.
  std::map<std::string, int> prefix_count;
  std::set<std::string> names;
  for (const scene::Frame& f : dataset.frames) {
    if (f.name.empty() || f.name.find('/') != std::string::npos || f.name.find('\\') != std::string::npos ||
        f.name == "." || f.name == "..")
      fail(ErrorCode::InvalidArgument, "ACE split '" + final_dir + "': frame name '" + f.name +
                                           "' is not a plain file name (rgb/ holds no subfolders)");
    if (!is_image_name(f.name))
      fail(ErrorCode::InvalidArgument, "ACE split '" + final_dir + "': frame '" + f.name + "' is not a .png/.jpg name");
    if (!names.insert(f.name).second)
      fail(ErrorCode::InvalidArgument, "ACE split '" + final_dir + "': two frames are named '" + f.name + "'");
    ++prefix_count[before_first_dot(f.name)];
  }
  bool first_dot = true;
  for (const auto& [prefix, n] : prefix_count)
    if (n > 1) first_dot = false;

  const fs::path root = dir;
  const fs::path final_rgb = fs::absolute(fs::path(final_dir) / "rgb");
  for (const char* sub : {"rgb", "poses", "calibration"}) make_dirs(root / sub);
  for (const scene::Frame& f : dataset.frames) {
    check_rigid_pose(f.camera_to_world, "frame '" + f.name + "'");
    const std::string key = first_dot ? before_first_dot(f.name) : without_extension(f.name);
    const std::string pose_name = first_dot ? key + ".pose.txt" : key + ".txt";
    const std::string calib_name = first_dot ? key + ".calibration.txt" : key + ".txt";
    write_text(root / "poses" / pose_name, format_pose_file(f.camera_to_world));
    write_text(root / "calibration" / calib_name, calibration_text(f));
    place_image(f, root / "rgb" / f.name, final_rgb, images);
  }
}

}  // namespace focustune::io
