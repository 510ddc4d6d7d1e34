#include "io/cambridge_dataset.h"

#include <algorithm>
#include <filesystem>
#include <map>

#include "common/error.h"
#include "scene/sfm_model.h"
#include "storage/text_lines.h"

namespace focustune::io {

scene::Dataset read_cambridge(const std::string& scene_dir, const std::string& list) {
  namespace fs = std::filesystem;
  const fs::path root = scene_dir;
  storage::TextLines lines((root / list).string());
  // "Visual Landmark scene::Dataset V1", "ImageFile, Camera Position [X Y Z W P Q R]", a blank line.
  for (int i = 0; i < 3; ++i)
    if (!lines.next())
      fail(ErrorCode::Format, lines.path() + ": the file ends inside its 3 header lines");
  scene::Dataset ds;
  ds.root = scene_dir;
  std::map<std::string, size_t> line_of;
  while (lines.next_data()) {
    storage::Fields f(lines);
    scene::Frame fr;
    fr.name = std::string(f.token("the image name"));
    Eigen::Vector3d c;
    for (int i = 0; i < 3; ++i) c[i] = f.number("a camera centre coordinate (X Y Z)");
    Eigen::Vector4d q;
    for (int i = 0; i < 4; ++i) q[i] = f.number("a quaternion value (W P Q R)");
    f.expect_end("the quaternion");
    if (const std::string problem = scene::quaternion_norm_problem(q); !problem.empty()) lines.fail(problem);
    const auto [it, fresh] = line_of.emplace(fr.name, lines.line_number());
    if (!fresh) lines.fail("'" + fr.name + "' is listed twice (first on line " + std::to_string(it->second) + ")");
    fr.image_path = (root / fr.name).string();
    fr.camera_to_world = scene::pose_from_rotation_and_centre(q, c);
    fr.principal_point_is_centre = true;
    ds.frames.push_back(std::move(fr));
  }
  if (ds.frames.empty()) fail(ErrorCode::Format, lines.path() + ": lists no frame");
  std::sort(ds.frames.begin(), ds.frames.end(), [](const scene::Frame& a, const scene::Frame& b) { return a.name < b.name; });
  return ds;
}

}  // namespace focustune::io
