#include "io/sevenscenes_dataset.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <filesystem>

#include "common/error.h"
#include "io/ace_dataset.h"
#include "storage/text_lines.h"

namespace focustune::io {

namespace {

namespace fs = std::filesystem;

constexpr const char* kColorSuffix = ".color.png";
constexpr const char* kPoseSuffix = ".pose.txt";

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::vector<std::string> read_7scenes_split_file(const std::string& path) {
  storage::TextLines lines(path);
  std::vector<std::string> out;
  while (lines.next_data()) {
    storage::Fields f(lines);
    const std::string_view t = f.token("a sequence name");
    f.expect_end("the sequence name");
    constexpr std::string_view kPrefix = "sequence";
    int n = -1;
    if (t.substr(0, kPrefix.size()) == kPrefix) {
      const char* first = t.data() + kPrefix.size();
      const auto [ptr, ec] = std::from_chars(first, t.data() + t.size(), n);
      if (ec != std::errc() || ptr != t.data() + t.size() || first == ptr) n = -1;
    }
    if (n < 0 || n > 99) lines.fail("expected 'sequenceN' (N in 0..99), found '" + std::string(t.substr(0, 40)) + "'");
    char name[16];
    std::snprintf(name, sizeof name, "seq-%02d", n);
    out.push_back(name);
  }
  if (out.empty()) fail(ErrorCode::Format, path + ": lists no sequence");
  return out;
}

scene::Dataset read_7scenes_sequences(const std::string& scene_dir, const std::vector<std::string>& sequences) {
  const fs::path root = scene_dir;
  std::error_code ec;
  if (!fs::is_directory(root, ec)) fail(ErrorCode::Io, "7-Scenes scene '" + scene_dir + "' is not a folder");
  std::vector<std::string> seqs = sequences;
  if (seqs.empty()) {
    for (const fs::directory_entry& e : fs::directory_iterator(root, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("seq-", 0) == 0 && e.is_directory()) seqs.push_back(name);
    }
    std::sort(seqs.begin(), seqs.end());
    if (seqs.empty()) fail(ErrorCode::Io, "7-Scenes scene '" + scene_dir + "' has no seq-* folders");
  }

  scene::Dataset ds;
  ds.root = scene_dir;
  for (const std::string& seq : seqs) {
    const fs::path dir = root / seq;
    if (!fs::is_directory(dir, ec)) fail(ErrorCode::Io, "7-Scenes sequence folder '" + dir.string() + "' does not exist");
    std::vector<std::string> names;
    for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (ends_with(name, kColorSuffix)) names.push_back(name);
    }
    if (ec) fail(ErrorCode::Io, "cannot list '" + dir.string() + "': " + ec.message());
    if (names.empty()) fail(ErrorCode::Io, "7-Scenes sequence '" + dir.string() + "' has no *" + kColorSuffix + " frames");
    for (const std::string& name : names) {
      const std::string stem = name.substr(0, name.size() - std::char_traits<char>::length(kColorSuffix));
      const fs::path pose = dir / (stem + kPoseSuffix);
      if (!fs::is_regular_file(pose, ec))
        fail(ErrorCode::Format, "7-Scenes: frame '" + (dir / name).string() + "' has no pose file '" + pose.string() + "'");
      scene::Frame fr;
      fr.name = seq + "/" + name;
      fr.image_path = (dir / name).string();
      fr.camera_to_world = read_pose_file(pose.string());
      fr.K = {525.0, 525.0, 320.0, 240.0};
      fr.principal_point_is_centre = false;
      ds.frames.push_back(std::move(fr));
    }
  }
  std::sort(ds.frames.begin(), ds.frames.end(), [](const scene::Frame& a, const scene::Frame& b) { return a.name < b.name; });
  return ds;
}

}  // namespace focustune::io
