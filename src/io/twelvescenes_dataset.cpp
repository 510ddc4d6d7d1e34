#include "io/twelvescenes_dataset.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "common/error.h"
#include "common/parse_number.h"
#include "io/ace_dataset.h"
#include "storage/text_lines.h"

namespace focustune::io {

namespace {

namespace fs = std::filesystem;

constexpr std::string_view kFramePrefix = "frame-";
constexpr std::string_view kColorSuffix = ".color.jpg";

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

// "key = value..." -> the key, and `f` left at the first value.
std::string_view key_of(storage::Fields& f) {
  const std::string_view key = f.token("a key");
  if (f.at_end() || f.token("'='") != "=") return {};
  return key;
}

// The tracker marks a lost frame by writing inf or nan into its pose (printf spells them "inf",
// "-nan", MSVC "1.#INF"): such a file is a skipped frame, not a broken one.
bool has_non_finite_token(const std::string& path) {
  storage::TextLines lines(path);
  while (lines.next_data()) {
    storage::Fields f(lines);
    while (!f.at_end()) {
      std::string t(f.token("a value"));
      for (char& c : t) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
      if (t.find("inf") != std::string::npos || t.find("nan") != std::string::npos) return true;
    }
  }
  return false;
}

}  // namespace

TwelveScenesCalibration read_12scenes_info(const std::string& path) {
  storage::TextLines lines(path);
  TwelveScenesCalibration c;
  bool have_k = false;
  while (lines.next_data()) {
    storage::Fields f(lines);
    const std::string_view key = key_of(f);
    if (key == "m_colorWidth" || key == "m_colorHeight") {
      const uint64_t v = f.count(std::string(key).c_str());
      f.expect_end(std::string(key).c_str());
      if (v == 0 || v > (1u << 20)) lines.fail(std::string(key) + " " + std::to_string(v) + " is not an image size");
      (key == "m_colorWidth" ? c.width : c.height) = static_cast<uint32_t>(v);
    } else if (key == "m_calibrationColorIntrinsic") {
      std::vector<double> v;
      while (!f.at_end()) v.push_back(f.number("an intrinsic matrix value"));
      // Row-major 4x4 (fx 0 cx 0 / 0 fy cy 0 / 0 0 1 0 / 0 0 0 1) as shipped, or a plain 3x3.
      const size_t n = v.size() == 16 ? 4 : v.size() == 9 ? 3 : 0;
      if (!n) lines.fail(std::to_string(v.size()) + " values; expected 16 (a 4x4 matrix) or 9 (a 3x3 K)");
      c.K = {v[0], v[n + 1], v[2], v[n + 2]};
      if (!(c.K.fx > 0) || !(c.K.fy > 0)) lines.fail("the colour intrinsics have a focal length <= 0");
      if (v[1] != 0 || v[n] != 0 || v[2 * n] != 0 || v[2 * n + 1] != 0 || v[2 * n + 2] != 1)
        lines.fail("the colour intrinsics are not 'fx 0 cx / 0 fy cy / 0 0 1' (skew or a bad last row)");
      have_k = true;
    }
  }
  if (!have_k) fail(ErrorCode::Format, path + ": no m_calibrationColorIntrinsic line");
  return c;
}

FrameRange read_12scenes_split_file(const std::string& path) {
  storage::TextLines lines(path);
  if (!lines.next_data()) fail(ErrorCode::Format, path + ": the file is empty, expected 'sequence0 [frames=N] ...'");
  storage::Fields f(lines);
  const std::string_view seq = f.token("the sequence name");
  if (seq != "sequence0") lines.fail("expected 'sequence0' (the test sequence) first, found '" + std::string(seq.substr(0, 40)) + "'");
  // "[frames=357]  [start=0 ; end=356]": key=value tokens, brackets and ';' as separators.
  uint64_t frames = 0, start = 0, end = 0;
  bool have_frames = false, have_start = false, have_end = false;
  while (!f.at_end()) {
    std::string_view t = f.token("a field");
    while (!t.empty() && (t.front() == '[')) t.remove_prefix(1);
    while (!t.empty() && (t.back() == ']' || t.back() == ';' || t.back() == ',')) t.remove_suffix(1);
    if (t.empty()) continue;
    const size_t eq = t.find('=');
    if (eq == std::string_view::npos) lines.fail("expected key=value fields, found '" + std::string(t.substr(0, 40)) + "'");
    const std::string_view key = t.substr(0, eq), value = t.substr(eq + 1);
    const Parsed<uint64_t> parsed = parse_unsigned(value);
    const uint64_t v = parsed.value;
    if (!parsed) lines.fail("'" + std::string(key) + "' has value '" + std::string(value.substr(0, 40)) + "', expected a frame count or number");
    if (key == "frames") have_frames = true, frames = v;
    else if (key == "start") have_start = true, start = v;
    else if (key == "end") have_end = true, end = v;
  }
  if (!have_frames || frames == 0) lines.fail("sequence0 needs '[frames=N]' with N > 0");
  if (have_start != have_end) lines.fail("sequence0 gives only one of start and end");
  if (have_start && (end < start || end - start + 1 != frames))
    lines.fail("sequence0's range [" + std::to_string(start) + ", " + std::to_string(end) + "] does not hold its " +
               std::to_string(frames) + " frames");
  return {start, start + frames - 1};
}

TwelveScenes read_12scenes(const std::string& scene_dir) {
  const fs::path root = scene_dir;
  const fs::path data = root / "data";
  std::error_code ec;
  if (!fs::is_directory(data, ec)) fail(ErrorCode::Io, "12-Scenes scene '" + scene_dir + "': the folder '" + data.string() + "' does not exist");
  TwelveScenes out;
  out.calibration = read_12scenes_info((root / "info.txt").string());
  const FrameRange test = read_12scenes_split_file((root / "split.txt").string());

  std::vector<std::string> names;
  for (fs::directory_iterator it(data, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (ends_with(name, kColorSuffix)) names.push_back(name);
  }
  if (ec) fail(ErrorCode::Io, "cannot list '" + data.string() + "': " + ec.message());
  if (names.empty()) fail(ErrorCode::Io, "12-Scenes scene '" + scene_dir + "': no *" + std::string(kColorSuffix) + " in '" + data.string() + "'");
  std::sort(names.begin(), names.end());

  out.train.root = out.test.root = scene_dir;
  for (const std::string& name : names) {
    const std::string stem = name.substr(0, name.size() - kColorSuffix.size());
    const Parsed<uint64_t> parsed = parse_unsigned(std::string_view(stem).substr(kFramePrefix.size()));
    const uint64_t number = parsed.value;
    if (stem.rfind(kFramePrefix, 0) != 0 || !parsed)
      fail(ErrorCode::Format, "12-Scenes: '" + (data / name).string() + "' is not named frame-NUMBER" + std::string(kColorSuffix));
    const bool is_test = number >= test.first && number <= test.last;
    const fs::path pose = data / (stem + ".pose.txt");
    if (!fs::is_regular_file(pose, ec))
      fail(ErrorCode::Format, "12-Scenes: frame '" + (data / name).string() + "' has no pose file '" + pose.string() + "'");
    if (has_non_finite_token(pose.string())) {
      (is_test ? out.skipped_test : out.skipped_train).push_back(name);
      continue;
    }
    scene::Frame fr;
    fr.name = name;
    fr.image_path = (data / name).string();
    fr.camera_to_world = read_pose_file(pose.string());
    fr.K = out.calibration.K;
    fr.principal_point_is_centre = false;
    (is_test ? out.test : out.train).frames.push_back(std::move(fr));
  }
  return out;
}

}  // namespace focustune::io
