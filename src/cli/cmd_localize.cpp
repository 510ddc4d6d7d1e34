// `focustune localize MAP IMAGE|DIR... --intrinsics F|fx,fy,cx,cy|FILE`: poses for photos without
// ground truth. One line per image on stdout (or --out): name, the world-to-camera quaternion and
// translation (ACE's convention), the inlier count; --json adds camera-to-world matrices.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "cli/common.h"
#include "cli/head_source_args.h"
#include "common/json_writer.h"
#include "common/parse_number.h"
#include "image/augment.h"
#include "io/ace_dataset.h"
#include "storage/atomic_file.h"
#include "io/image_file.h"
#include "io/pose_file.h"

namespace focustune::cli {

namespace {

namespace fs = std::filesystem;

struct LocalizeCliOptions {
  std::vector<std::string> inputs;  // [MAP] IMAGE|DIR...
  HeadSourceArgs heads;
  std::string intrinsics;
  localize::LocalizerOptions localizer;  // its height 0: the map's
  std::string out, json;
};

// --intrinsics: "F" (principal point at the image centre), "fx,fy,cx,cy" (pixels of the image as
// given), or a calibration file in ACE's format (a focal length or a 3x3 K).
struct IntrinsicsArg {
  scene::Frame frame;  // K and principal_point_is_centre, as the dataset readers fill them
};

IntrinsicsArg parse_intrinsics(const std::string& text) {
  IntrinsicsArg a;
  if (text.empty()) fail(ErrorCode::InvalidArgument, "localize needs --intrinsics (F, fx,fy,cx,cy or a calibration file)");
  if (fs::is_regular_file(text)) {
    io::read_calibration_file(text, a.frame);
    return a;
  }
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const Parsed<double> x = parse_real(item);
    if (!x || !std::isfinite(x.value))
      fail(ErrorCode::InvalidArgument, "--intrinsics '" + text + "': '" + item +
                                           "' is not a number (and no such calibration file exists)");
    v.push_back(x.value);
  }
  if (v.size() == 1) {
    a.frame.K = {v[0], v[0], 0, 0};
    a.frame.principal_point_is_centre = true;
  } else if (v.size() == 4) {
    a.frame.K = {v[0], v[1], v[2], v[3]};
  } else {
    fail(ErrorCode::InvalidArgument, "--intrinsics '" + text + "' must be F or fx,fy,cx,cy (" +
                                         std::to_string(v.size()) + " numbers given)");
  }
  if (!(a.frame.K.fx > 0) || !(a.frame.K.fy > 0))
    fail(ErrorCode::InvalidArgument, "--intrinsics '" + text + "': focal lengths must be positive");
  return a;
}

// Images named on the command line, and the images of named folders (sorted, not recursive).
std::vector<std::string> image_files(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const std::string& in : inputs) {
    std::error_code ec;
    if (fs::is_directory(in, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(in, ec))
        if (e.is_regular_file() && io::is_image_name(e.path().filename().string())) found.push_back(e.path().string());
      if (ec) fail(ErrorCode::Io, "localize: cannot list '" + in + "': " + ec.message());
      if (found.empty()) fail(ErrorCode::Io, "localize: no .png/.jpg images in '" + in + "'");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else if (fs::exists(in, ec)) {
      files.push_back(in);
    } else {
      fail(ErrorCode::Io, "localize: '" + in + "' does not exist");
    }
  }
  return files;
}

std::string matrix_json(const geometry::Pose& p) {
  std::vector<std::string> rows;
  for (int r = 0; r < 4; ++r) rows.push_back(json_number_array({p(r, 0), p(r, 1), p(r, 2), p(r, 3)}));
  return json_array(rows);
}

int cmd_localize(const GlobalOptions& g, const LocalizeCliOptions& o) {
  HeadSourceArgs ha = o.heads;
  std::vector<std::string> inputs = o.inputs;
  if (ha.ace_head.empty()) {
    if (inputs.size() < 2) fail(ErrorCode::InvalidArgument, "localize takes a map file and at least one image or folder");
    ha.map = inputs.front();
    inputs.erase(inputs.begin());
  }
  const IntrinsicsArg intrinsics = parse_intrinsics(o.intrinsics);
  const std::vector<std::string> files = image_files(inputs);
  localize::HeadSource source = resolve_head_source(g, ha);

  gpu::Context ctx(context_options(g));
  localize::Localizer localizer(ctx, source, o.localizer);

  std::string lines, json_items;
  uint32_t localized = 0;
  for (const std::string& file : files) {
    const image::RgbaImage img = io::load_image(file);
    const localize::Localization loc = localizer.localize(img, intrinsics.frame.intrinsics(img.width, img.height));
    const std::string name = fs::path(file).filename().string();
    const bool has_pose = loc.camera_to_world.allFinite();
    localized += loc.success;
    // A frame without any hypothesis still gets its line (identity, 0 inliers), as ACE writes it.
    const std::string line =
        io::format_localization(name, has_pose ? loc.camera_to_world : geometry::Pose::Identity(), loc.inliers);
    if (o.out.empty()) {
      std::printf("%s\n", line.c_str());
      std::fflush(stdout);
    }
    lines += line + "\n";
    if (!o.json.empty()) {
      JsonObject item;
      item.text("image", file);
      item.text("name", name);
      item.integer("success", loc.success ? 1 : 0);
      item.integer("inliers", loc.inliers);
      item.integer("head", loc.head);
      item.integers("heads_run", std::vector<uint64_t>(loc.heads_run.begin(), loc.heads_run.end()));
      item.number("ms_backbone", loc.backbone_ms, 6);
      item.number("ms_head", loc.head_ms, 6);
      item.number("ms_ransac", loc.ransac_ms, 6);
      item.json("camera_to_world", has_pose ? matrix_json(loc.camera_to_world) : std::string("null"));
      std::string body = item.str();
      body.pop_back();  // the trailing newline
      json_items += (json_items.empty() ? "" : ",\n") + body;
    }
    if (g.verbose)
      std::fprintf(stderr, "%s: %u inliers (head %u), backbone %.1f ms, head %.1f ms, ransac %.1f ms\n", name.c_str(),
                   loc.inliers, loc.head, loc.backbone_ms, loc.head_ms, loc.ransac_ms);
  }
  if (!o.out.empty()) storage::write_file_atomically(o.out, lines);
  if (!o.json.empty()) storage::write_file_atomically(o.json, "[\n" + json_items + "\n]\n");
  if (!g.quiet) std::fprintf(stderr, "localized %u of %zu images\n", localized, files.size());
  print_profile(ctx, g);
  return kExitOk;
}

}  // namespace

void add_localize_command(CLI::App& app, const GlobalOptions& g, int& code) {
  auto o = std::make_shared<LocalizeCliOptions>();
  CLI::App* cmd = app.add_subcommand("localize", "Camera poses for photos of a mapped scene (no ground truth needed)");
  cmd->add_option("inputs", o->inputs, "MAP IMAGE|DIR...: the map, then images or folders of images")->required();
  cmd->add_option("--intrinsics", o->intrinsics,
                  "F (focal length in pixels, principal point at the centre), fx,fy,cx,cy, or a calibration file "
                  "(ACE format: a focal length or a 3x3 K)")
      ->required();
  add_head_source_options(cmd, o->heads);
  cmd->add_option("--height", o->localizer.height, "Resize queries to this many rows (default: the map's)")
      ->check(CLI::Range(image::kMinHeight, image::kMaxHeight));
  add_ransac_options(cmd, o->localizer.ransac);
  add_cluster_selection_option(cmd, o->localizer.top_clusters);
  cmd->add_option("-o,--out", o->out, "Write the lines (name qw qx qy qz tx ty tz inliers, world-to-camera) here");
  cmd->add_option("--json", o->json, "Write a JSON array with camera-to-world matrices, inliers and timings");
  cmd->callback([&g, &code, o] { code = run_guarded([&] { return cmd_localize(g, *o); }); });
}

}  // namespace focustune::cli
