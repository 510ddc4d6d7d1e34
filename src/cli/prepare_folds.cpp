#include "cli/prepare_folds.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/common.h"
#include "cli/prepare_output.h"
#include "cli/prepare_sfm.h"
#include "common/json_writer.h"
#include "eval/coverage.h"
#include "io/ace_dataset.h"
#include "io/ace_layout_writer.h"
#include "io/colmap_model.h"
#include "io/colmap_writer.h"
#include "io/sfm_match.h"
#include "jobs/validation_folds.h"
#include "storage/atomic_file.h"

namespace focustune::cli {

namespace {

namespace fs = std::filesystem;

struct FoldsOptions {
  std::string split, out, sfm, test_split;
  jobs::FoldOptions folds;
  bool force = false;
};

scene::Dataset subset(const scene::Dataset& ds, const std::vector<size_t>& indices) {
  scene::Dataset out;
  out.root = ds.root;
  for (size_t i : indices) out.frames.push_back(ds.frames[i]);
  return out;
}

std::vector<geometry::Pose> poses_of(const scene::Dataset& ds) {
  std::vector<geometry::Pose> p;
  for (const scene::Frame& f : ds.frames) p.push_back(f.camera_to_world);
  return p;
}

std::string coverage_json(const eval::CoverageSummary& c) {
  JsonObject j;
  j.integer("queries", c.queries);
  j.number("median_nearest_camera_m", c.median_nearest_camera_m, 9);
  j.number("median_view_gap_deg", c.median_view_gap_deg, 9);
  j.number("pct_without_near_camera", c.pct_without_near_camera, 9);
  return j.str();
}

void print_row(const std::string& what, size_t mapping, const eval::CoverageSummary& c) {
  std::printf("  %-56s %5zu %5zu   %6.3f m  %5.1f deg  %5.1f%%\n", what.c_str(), mapping, c.queries,
              c.median_nearest_camera_m, c.median_view_gap_deg, c.pct_without_near_camera);
}

int prepare_folds(const FoldsOptions& o) {
  const scene::Dataset split = io::read_ace_split(o.split);
  std::vector<std::string> names;
  for (const scene::Frame& f : split.frames) names.push_back(f.name);
  const std::vector<jobs::ValidationFold> folds = jobs::plan_validation_folds(names, o.folds);

  std::optional<scene::SfmModel> model;
  std::vector<int32_t> model_image;
  if (!o.sfm.empty()) {
    model = io::read_colmap_model(o.sfm);
    model_image = io::match_frames_to_sfm(split, *model, split.frames.size()).model_image_of_frame;
  }

  std::vector<std::string> inputs = {o.split};
  if (!o.sfm.empty()) inputs.push_back(o.sfm);
  StagedFolder out(o.out, o.force, inputs);
  std::printf("%zu validation folds of %s (gap %zu, margin %zu) -> %s\n", folds.size(), o.split.c_str(),
              o.folds.gap, o.folds.margin, o.out.c_str());
  std::printf("  %-56s %5s %5s   %s\n", "fold: held-out segment", "maps", "asks",
              "median nearest camera, view gap within 0.25 m, none within 0.25 m");
  std::vector<std::string> fold_json;
  for (size_t k = 0; k < folds.size(); ++k) {
    const jobs::ValidationFold& fold = folds[k];
    const std::string name = "fold-" + std::to_string(k + 1);
    const fs::path staged = fs::path(out.path()) / name, final_dir = fs::path(o.out) / name;
    const scene::Dataset train = subset(split, fold.mapping), test = subset(split, fold.queries);
    fs::create_directories(staged);
    io::write_ace_split(train, (staged / "train").string(), (final_dir / "train").string());
    io::write_ace_split(test, (staged / "test").string(), (final_dir / "test").string());
    JsonObject j;
    j.text("name", name);
    j.text("segment", fold.segment_first + " .. " + fold.segment_last);
    j.integer("mapping_frames", train.frames.size());
    j.text("first_query", test.frames.front().name);
    j.text("last_query", test.frames.back().name);
    const eval::CoverageSummary coverage = eval::summarize_coverage(eval::query_coverage(poses_of(train), poses_of(test)));
    j.json("coverage", coverage_json(coverage));
    if (model) {
      std::vector<int32_t> images;
      for (size_t i : fold.mapping) images.push_back(model_image[i]);
      // A point only the held-out frames (and one mapping frame) saw would not be in a model
      // made from the mapping frames alone.
      const scene::SfmModel sfm = drop_short_tracks(sfm_for_frames(*model, images, train), 2);
      fs::create_directories(staged / "sfm");
      io::write_colmap_text_model(sfm, (staged / "sfm").string());
      j.integer("sfm_points", sfm.points.size());
    }
    fold_json.push_back(j.str());
    print_row(name + ": " + fold.segment_first + " .. " + fold.segment_last, train.frames.size(), coverage);
  }
  JsonObject summary;
  summary.text("split", o.split);
  summary.integer("gap", o.folds.gap);
  summary.integer("margin", o.folds.margin);
  summary.integer("segment_frames", o.folds.segment_frames);
  summary.json("folds", json_array(fold_json));
  if (!o.test_split.empty()) {
    const scene::Dataset test = io::read_ace_split(o.test_split);
    const eval::CoverageSummary c = eval::summarize_coverage(eval::query_coverage(poses_of(split), poses_of(test)));
    summary.json("test_split_coverage", coverage_json(c));
    print_row("the test split " + o.test_split, split.frames.size(), c);
  }
  storage::write_file_atomically((fs::path(out.path()) / "folds.json").string(), summary.str());
  out.commit();
  std::printf("map each fold: focustune map %s/fold-K/train MAP%s; eval MAP %s/fold-K/test\n", o.out.c_str(),
              model ? (" --sfm " + o.out + "/fold-K/sfm").c_str() : "", o.out.c_str());
  return kExitOk;
}

}  // namespace

void add_prepare_folds_command(CLI::App* prepare, int& code) {
  auto o = std::make_shared<FoldsOptions>();
  CLI::App* cmd = prepare->add_subcommand(
      "folds", "Validation folds of a mapping split: per segment, map the rest and query its middle -> OUT/fold-K/{train,test,sfm}");
  cmd->add_option("split", o->split, "The mapping split (ACE layout: rgb/, poses/, calibration/)")->required();
  cmd->add_option("out", o->out, "Output folder (must be empty or new, unless --force)")->required();
  cmd->add_flag("--force", o->force, "Replace a non-empty output folder");
  cmd->add_option("--sfm", o->sfm, "The split's SfM model (COLMAP .bin or .txt): each fold gets the part its mapping frames saw");
  cmd->add_option("--gap", o->folds.gap, "Frames held out of mapping in the middle of each segment (all when larger)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--margin", o->folds.margin, "Held-out frames at each end of the gap that are not queried")
      ->capture_default_str();
  cmd->add_option("--segment-frames", o->folds.segment_frames,
                  "Segments of N consecutive frames (default: each run of consecutive frame numbers)");
  cmd->add_option("--test-split", o->test_split,
                  "Also print how far this query split lies from the whole mapping split, to compare with the folds");
  cmd->callback([&code, o] { code = run_guarded([&] { return prepare_folds(*o); }); });
}

}  // namespace focustune::cli
