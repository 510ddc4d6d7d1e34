#include "io/ace_dataset.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <set>

#include <Eigen/LU>

#include "common/error.h"
#include "storage/text_lines.h"

namespace focustune::io {

namespace {

namespace fs = std::filesystem;

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Plain files of `dir` (not recursive), sorted; Error(Io) if it is not a readable folder.
std::vector<std::string> list_files(const fs::path& dir, const std::string& role) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    fail(ErrorCode::Io, "ACE split: the " + role + " folder '" + dir.string() + "' does not exist");
  std::vector<std::string> names;
  fs::directory_iterator it(dir, ec), end;
  if (ec) fail(ErrorCode::Io, "cannot list '" + dir.string() + "': " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) fail(ErrorCode::Io, "cannot list '" + dir.string() + "': " + ec.message());
    std::error_code ec2;
    if (it->is_regular_file(ec2)) names.push_back(it->path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::string before_first_dot(const std::string& name) { return name.substr(0, name.find('.')); }

std::string without_extension(const std::string& name) {
  const size_t dot = name.rfind('.');
  return dot == std::string::npos ? name : name.substr(0, dot);
}

// key -> file name, for the .txt files of a folder; two files with one key is an error, since
// which of them belongs to the image would be a guess.
std::map<std::string, std::string> index_by_key(const fs::path& dir, const std::string& role, bool first_dot) {
  std::map<std::string, std::string> out;
  for (const std::string& name : list_files(dir, role)) {
    if (lower(fs::path(name).extension().string()) != ".txt") continue;
    const std::string key = first_dot ? before_first_dot(name) : without_extension(name);
    const auto [it, fresh] = out.emplace(key, name);
    if (!fresh)
      fail(ErrorCode::Format, "ACE split: '" + (dir / it->second).string() + "' and '" + name +
                                  "' both match frames named '" + key + ".*'");
  }
  return out;
}

std::string range_where(const storage::TextLines& lines, size_t first_line, size_t last_line) {
  return lines.path() + ":" + std::to_string(first_line) + "-" + std::to_string(last_line);
}

}  // namespace

bool is_image_name(const std::string& name) {
  const std::string ext = lower(fs::path(name).extension().string());
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

void check_rigid_pose(const geometry::Pose& pose, const std::string& where) {
  const std::string problem = geometry::rigid_pose_problem(pose);
  if (!problem.empty()) fail(ErrorCode::Format, where + ": " + problem);
}

std::string format_pose_file(const geometry::Pose& p) {
  std::string out;
  char buf[160];
  for (int r = 0; r < 4; ++r) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g\n", p(r, 0), p(r, 1), p(r, 2), p(r, 3));
    out += buf;
  }
  return out;
}

geometry::Pose read_pose_file(const std::string& path) {
  storage::TextLines lines(path);
  geometry::Pose pose;
  size_t row_line[4] = {0, 0, 0, 0};
  for (int r = 0; r < 4; ++r) {
    if (!lines.next_data())
      focustune::fail(ErrorCode::Format, lines.where() + ": the file ends after " + std::to_string(r) +
                                             " rows, expected a 4x4 camera-to-world matrix");
    row_line[r] = lines.line_number();
    storage::Fields f(lines);
    for (int c = 0; c < 4; ++c) pose(r, c) = f.number("a matrix value (4 per row)");
    f.expect_end("4 values");
  }
  if (lines.next_data()) lines.fail("unexpected content after the 4x4 matrix");
  const Eigen::RowVector4d last = pose.row(3);
  if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-6)
    fail(ErrorCode::Format, path + ":" + std::to_string(row_line[3]) + ": the last row must be 0 0 0 1");
  for (int r = 0; r < 3; ++r) {
    const double n = pose.block<1, 3>(r, 0).norm();
    if (std::abs(n - 1.0) > geometry::kRotationTolerance)
      fail(ErrorCode::Format, path + ":" + std::to_string(row_line[r]) + ": rotation row " + std::to_string(r + 1) +
                                  " has norm " + std::to_string(n) + ", expected 1 (a rigid camera-to-world pose)");
  }
  check_rigid_pose(pose, range_where(lines, row_line[0], row_line[2]));
  return pose;
}

void read_calibration_file(const std::string& path, scene::Frame& frame) {
  storage::TextLines lines(path);
  std::vector<double> v;
  size_t first_line = 0, last_line = 0;
  while (lines.next_data()) {
    if (!first_line) first_line = lines.line_number();
    last_line = lines.line_number();
    storage::Fields f(lines);
    while (!f.at_end()) {
      v.push_back(f.number("a calibration value"));
      if (v.size() > 9) lines.fail("more than 9 values; expected 1 (the focal length) or 9 (a 3x3 K)");
    }
  }
  if (v.size() == 1) {
    if (!(v[0] > 0)) fail(ErrorCode::Format, path + ":" + std::to_string(first_line) + ": focal length " + std::to_string(v[0]) + " is not positive");
    frame.K = {v[0], v[0], 0, 0};
    frame.principal_point_is_centre = true;
    return;
  }
  const std::string where = path + ":" + std::to_string(first_line) + "-" + std::to_string(last_line);
  if (v.size() != 9)
    fail(ErrorCode::Format, (v.empty() ? path : where) + ": " + std::to_string(v.size()) +
                                " values; expected 1 (the focal length) or 9 (a 3x3 K)");
  const double fx = v[0], skew = v[1], cx = v[2], fy = v[4], cy = v[5];
  if (!(fx > 0) || !(fy > 0)) fail(ErrorCode::Format, where + ": K has a focal length <= 0");
  if (v[3] != 0 || v[6] != 0 || v[7] != 0 || std::abs(v[8] - 1) > 1e-9)
    fail(ErrorCode::Format, where + ": K's lower triangle and last row must be 0 / 0 0 1");
  if (std::abs(skew) > 1e-9 * fx) fail(ErrorCode::Format, where + ": K has skew " + std::to_string(skew) + ", which is not supported");
  frame.K = {fx, fy, cx, cy};
  frame.principal_point_is_centre = false;
}

scene::Dataset read_ace_split(const std::string& dir) {
  const fs::path root = dir;
  std::vector<std::string> images;
  for (const std::string& name : list_files(root / "rgb", "rgb"))
    if (is_image_name(name)) images.push_back(name);
  if (images.empty()) fail(ErrorCode::Io, "ACE split '" + dir + "': no .png/.jpg images in '" + (root / "rgb").string() + "'");

  // The prefix before the first '.' pairs 'x.color.jpg' with 'x.pose.txt'; when it does not tell
  // the images apart ('img.01.jpg', 'img.02.jpg'), the name without its extension does.
  std::map<std::string, int> seen;
  bool first_dot = true;
  for (const std::string& name : images)
    if (++seen[before_first_dot(name)] > 1) first_dot = false;
  const auto poses = index_by_key(root / "poses", "poses", first_dot);
  const auto calibrations = index_by_key(root / "calibration", "calibration", first_dot);

  scene::Dataset ds;
  ds.root = dir;
  ds.frames.reserve(images.size());
  for (const std::string& name : images) {
    const std::string key = first_dot ? before_first_dot(name) : without_extension(name);
    const auto pose = poses.find(key);
    if (pose == poses.end())
      fail(ErrorCode::Format, "ACE split '" + dir + "': image '" + name + "' has no pose file '" + key +
                                  ".*.txt' in '" + (root / "poses").string() + "'");
    const auto calib = calibrations.find(key);
    if (calib == calibrations.end())
      fail(ErrorCode::Format, "ACE split '" + dir + "': image '" + name + "' has no calibration file '" + key +
                                  ".*.txt' in '" + (root / "calibration").string() + "'");
    scene::Frame fr;
    fr.name = name;
    fr.image_path = (root / "rgb" / name).string();
    fr.camera_to_world = read_pose_file((root / "poses" / pose->second).string());
    read_calibration_file((root / "calibration" / calib->second).string(), fr);
    ds.frames.push_back(std::move(fr));
  }
  // A pose or calibration without its image means the folders disagree about the frames (an
  // image deleted, or files from another capture mixed in): mapping a subset silently is worse.
  std::set<std::string> keys;
  for (const std::string& name : images) keys.insert(first_dot ? before_first_dot(name) : without_extension(name));
  for (const auto* files : {&poses, &calibrations}) {
    size_t orphans = 0;
    std::string first;
    for (const auto& [key, file] : *files)
      if (!keys.count(key) && orphans++ == 0) first = file;
    if (orphans)
      fail(ErrorCode::Format, "ACE split '" + dir + "': " + std::to_string(orphans) + " of the " +
                                  std::to_string(files->size()) + " files in '" +
                                  (root / (files == &poses ? "poses" : "calibration")).string() +
                                  "' have no image in rgb/ (first: '" + first + "'); " + std::to_string(images.size()) +
                                  " images");
  }
  return ds;
}

}  // namespace focustune::io
