// `focustune prepare`: datasets in their published layouts -> the ACE layout `map` and `eval` read,
// plus the COLMAP models `map --sfm` samples around. Each subcommand only picks the reader for
// its layout (src/io) and hands the frames to the one ACE-split writer; the whole output is built
// in a staging folder and renamed into place at the end.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "cli/common.h"
#include "cli/prepare_folds.h"
#include "cli/prepare_output.h"
#include "cli/prepare_sfm.h"
#include "image/image.h"
#include "io/ace_dataset.h"
#include "io/ace_layout_writer.h"
#include "storage/atomic_file.h"
#include "io/cambridge_dataset.h"
#include "io/colmap_model.h"
#include "io/colmap_writer.h"
#include "io/image_file.h"
#include "io/nvm_model.h"
#include "io/sevenscenes_dataset.h"
#include "io/sfm_match.h"
#include "storage/text_lines.h"
#include "io/twelvescenes_dataset.h"

namespace focustune::cli {

namespace {

namespace fs = std::filesystem;

struct PrepareOptions {
  std::string in, images, out;
  bool force = false, copy = false, absolute_links = false;
  // 12scenes
  bool full_k = false;
  // colmap-known-poses
  std::string image_ids, image_list;
  // colmap
  std::string test_list;
  uint32_t test_every = 0;
};

io::ImageTransfer transfer(const PrepareOptions& o) {
  if (o.copy && o.absolute_links) fail(ErrorCode::InvalidArgument, "prepare: --copy and --absolute-links exclude each other");
  return o.copy ? io::ImageTransfer::Copy : o.absolute_links ? io::ImageTransfer::AbsoluteLink : io::ImageTransfer::RelativeLink;
}

// Writes each named split under the staging folder, renames it into place, says what went where.
int write_splits(const PrepareOptions& o, const std::string& what,
                 const std::vector<std::pair<std::string, const scene::Dataset*>>& splits,
                 const std::vector<std::string>& inputs, const scene::SfmModel* train_sfm = nullptr) {
  StagedFolder out(o.out, o.force, inputs);
  for (const auto& [name, ds] : splits)
    io::write_ace_split(*ds, (fs::path(out.path()) / name).string(), (fs::path(o.out) / name).string(), transfer(o));
  if (train_sfm) {
    const fs::path dir = fs::path(out.path()) / "train" / "sfm";
    std::error_code ec;
    if (!fs::create_directory(dir, ec)) fail(ErrorCode::Io, "prepare: cannot create the folder '" + dir.string() + "': " + ec.message());
    io::write_colmap_text_model(*train_sfm, dir.string());
  }
  out.commit();
  std::printf("%s -> %s:", what.c_str(), o.out.c_str());
  for (const auto& [name, ds] : splits) std::printf(" %s %zu frames%s", name.c_str(), ds->frames.size(), &name == &splits.back().first ? "" : ",");
  std::printf("\n");
  if (train_sfm)
    std::printf("SfM model %s/train/sfm: %zu images, %zu points (map --sfm %s/train/sfm)\n", o.out.c_str(),
                train_sfm->images.size(), train_sfm->points.size(), o.out.c_str());
  return kExitOk;
}

void flatten_names(scene::Dataset& ds, char separator) {
  for (scene::Frame& f : ds.frames) f.name = io::flatten_frame_name(f.name, separator);
}

int prepare_7scenes(const PrepareOptions& o) {
  const fs::path root = o.in;
  const std::vector<std::string> train_seqs = io::read_7scenes_split_file((root / "TrainSplit.txt").string());
  const std::vector<std::string> test_seqs = io::read_7scenes_split_file((root / "TestSplit.txt").string());
  for (const std::string& s : test_seqs)
    for (const std::string& t : train_seqs)
      if (s == t) fail(ErrorCode::Format, "7-Scenes '" + o.in + "': " + s + " is in both TrainSplit.txt and TestSplit.txt");
  scene::Dataset train = io::read_7scenes_sequences(o.in, train_seqs);
  scene::Dataset test = io::read_7scenes_sequences(o.in, test_seqs);
  for (scene::Dataset* ds : {&train, &test}) {
    // ACE's files for the original poses: the focal alone, since 7-Scenes' principal point
    // (320, 240) is the centre of its 640x480 colour images. Names keep their sequence.
    for (scene::Frame& f : ds->frames) {
      f.K = {f.K.fx, f.K.fy, 0, 0};
      f.principal_point_is_centre = true;
    }
    flatten_names(*ds, '-');
  }
  return write_splits(o, "7-Scenes " + o.in, {{"train", &train}, {"test", &test}}, {o.in});
}

int prepare_12scenes(const PrepareOptions& o) {
  io::TwelveScenes scene = io::read_12scenes(o.in);
  const geometry::Intrinsics K = scene.calibration.K;
  for (scene::Dataset* ds : {&scene.train, &scene.test}) {
    if (!o.full_k)
      for (scene::Frame& f : ds->frames) {
        // As DSAC* and ACE set 12-Scenes up: one focal, the mean of fx and fy, at the centre.
        const double focal = (K.fx + K.fy) / 2;
        f.K = {focal, focal, 0, 0};
        f.principal_point_is_centre = true;
      }
  }
  for (const auto& [name, ds] : {std::pair{"train", &scene.train}, std::pair{"test", &scene.test}})
    if (ds->frames.empty()) fail(ErrorCode::Format, "12-Scenes '" + o.in + "': no " + name + " frame has a valid pose");
  const size_t skipped = scene.skipped_train.size() + scene.skipped_test.size();
  if (skipped) {
    std::printf("skipped %zu frames with invalid (inf/nan) poses: %zu train, %zu test (first: %s)\n", skipped,
                scene.skipped_train.size(), scene.skipped_test.size(),
                (scene.skipped_test.empty() ? scene.skipped_train : scene.skipped_test).front().c_str());
  }
  return write_splits(o, "12-Scenes " + o.in, {{"train", &scene.train}, {"test", &scene.test}}, {o.in});
}

// Frames of one Cambridge list that DSAC*'s and ACE's setup leaves out: those the NVM does not
// hold (no focal length) and those whose world-to-camera translation exceeds 10 km (outliers of
// the reconstruction). Removed from `ds` and `image_of_frame` alike; returns their names.
std::vector<std::string> drop_cambridge_outliers(scene::Dataset& ds, std::vector<int32_t>& image_of_frame, size_t& missing) {
  constexpr double kMaxTranslation = 10000;
  std::vector<std::string> dropped;
  scene::Dataset kept;
  kept.root = ds.root;
  std::vector<int32_t> kept_images;
  for (size_t f = 0; f < ds.frames.size(); ++f) {
    const geometry::Pose& p = ds.frames[f].camera_to_world;
    const Eigen::Vector3d t = -p.topLeftCorner<3, 3>().transpose() * p.topRightCorner<3, 1>();
    const bool absent = image_of_frame[f] < 0;
    if (absent || t.cwiseAbs().maxCoeff() > kMaxTranslation) {
      missing += absent;
      dropped.push_back(ds.frames[f].name);
      continue;
    }
    kept.frames.push_back(std::move(ds.frames[f]));
    kept_images.push_back(image_of_frame[f]);
  }
  ds = std::move(kept);
  image_of_frame = std::move(kept_images);
  return dropped;
}

int prepare_cambridge(const PrepareOptions& o) {
  const fs::path root = o.in;
  scene::Dataset train = io::read_cambridge(o.in, "dataset_train.txt");
  scene::Dataset test = io::read_cambridge(o.in, "dataset_test.txt");
  const std::string nvm = (root / "reconstruction.nvm").string();
  std::vector<scene::SfmModel> models = io::read_nvm(nvm);
  if (models.size() > 1)
    std::fprintf(stderr, "focustune: %s holds %zu models; using the first\n", nvm.c_str(), models.size());
  scene::SfmModel& model = models.front();
  // The list and the model name an image alike up to the extension (.png list, .jpg model).
  std::vector<int32_t> train_image = io::match_frames_to_sfm(train, model).model_image_of_frame;
  std::vector<int32_t> test_image = io::match_frames_to_sfm(test, model).model_image_of_frame;
  size_t missing = 0;
  const std::vector<std::string> dropped_train = drop_cambridge_outliers(train, train_image, missing);
  const std::vector<std::string> dropped_test = drop_cambridge_outliers(test, test_image, missing);
  if (!dropped_train.empty() || !dropped_test.empty())
    std::printf("skipped %zu frames as ACE's setup does: %zu train, %zu test; %zu not in %s, %zu with a translation "
                "over 10 km (first: %s)\n",
                dropped_train.size() + dropped_test.size(), dropped_train.size(), dropped_test.size(), missing,
                nvm.c_str(), dropped_train.size() + dropped_test.size() - missing,
                (dropped_train.empty() ? dropped_test : dropped_train).front().c_str());
  for (const auto& [name, ds] : {std::pair{"train", &train}, std::pair{"test", &test}})
    if (ds->frames.empty()) fail(ErrorCode::Format, "Cambridge '" + o.in + "': no " + name + " frame is left");

  // The NVM's focal lengths are for the images as shipped: the images keep their size.
  io::SfmMatch train_match, test_match;
  train_match.model_image_of_frame = train_image;
  test_match.model_image_of_frame = test_image;
  io::intrinsics_from_sfm(train, model, train_match);
  io::intrinsics_from_sfm(test, model, test_match);

  // The mapping images' sizes put the NVM's centre-relative observations into pixels.
  for (size_t f = 0; f < train.frames.size(); ++f) {
    const image::RgbaImage img = io::load_image(train.frames[f].image_path);
    scene::set_image_size(model, static_cast<size_t>(train_image[f]), img.width, img.height);
  }
  // DSAC*'s and ACE's names: "seq1/frame00001.png" -> "seq1_frame00001.png".
  flatten_names(train, '_');
  flatten_names(test, '_');
  const scene::SfmModel sfm = sfm_for_frames(model, train_image, train);
  return write_splits(o, "Cambridge " + o.in, {{"train", &train}, {"test", &test}}, {o.in}, &sfm);
}

int prepare_known_poses(const PrepareOptions& o) {
  const scene::Dataset ds = io::read_ace_split(o.in);
  io::ColmapWriteOptions w;
  if (!o.image_ids.empty()) w.image_ids = read_image_ids(o.image_ids, ds);
  const scene::SfmModel model = known_poses_model(ds);
  StagedFolder out(o.out, o.force, {o.in});
  io::write_colmap_text_model(model, out.path(), w);
  out.commit();
  if (!o.image_list.empty()) {
    std::string list;
    for (const scene::Frame& f : ds.frames) list += f.name + "\n";
    storage::write_file_atomically(o.image_list, list);
  }
  std::printf("known-poses model of %s -> %s: %zu images (%s), %zu cameras, no points%s%s\n", o.in.c_str(),
              o.out.c_str(), model.images.size(), o.image_ids.empty() ? "ids 1.." : "ids from the database list",
              model.cameras.size(), o.image_list.empty() ? "" : "; image list ", o.image_list.c_str());
  return kExitOk;
}

// Which model images are queries: those a list names, or every Nth in name order.
std::vector<bool> test_images(const PrepareOptions& o, const scene::SfmModel& model) {
  std::vector<bool> is_test(model.images.size(), false);
  if (!o.test_list.empty() && o.test_every)
    fail(ErrorCode::InvalidArgument, "prepare colmap: --test-list and --test-every exclude each other");
  if (!o.test_list.empty()) {
    std::unordered_map<std::string, size_t> index;
    for (size_t i = 0; i < model.images.size(); ++i) index.emplace(model.images[i].name, i);
    storage::TextLines lines(o.test_list);
    while (lines.next_data()) {
      const std::string name(storage::Fields(lines).rest());
      const auto it = index.find(name);
      if (it == index.end()) lines.fail("'" + name + "' is not an image of the model " + model.path);
      is_test[it->second] = true;
    }
  } else if (o.test_every) {
    std::vector<size_t> order(model.images.size());
    for (size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return model.images[a].name < model.images[b].name; });
    for (size_t k = 0; k < order.size(); ++k) is_test[order[k]] = k % o.test_every == o.test_every - 1;
  }
  return is_test;
}

int prepare_colmap(const PrepareOptions& o) {
  const scene::SfmModel model = io::read_colmap_model(o.in);
  const std::vector<bool> is_test = test_images(o, model);
  scene::Dataset train, test;
  train.root = test.root = o.images;
  std::vector<int32_t> train_image;
  std::unordered_set<std::string> warned;
  for (size_t i = 0; i < model.images.size(); ++i) {
    const scene::SfmImage& im = model.images[i];
    const scene::SfmCamera& cam = model.cameras.at(static_cast<size_t>(im.camera));
    if (cam.model != "PINHOLE" && cam.model != "SIMPLE_PINHOLE" && warned.insert(cam.model).second)
      std::fprintf(stderr,
                   "focustune: %s has %s cameras: their distortion is ignored (for distorted images run "
                   "`colmap image_undistorter` first and prepare its sparse/ and images/)\n",
                   model.path.c_str(), cam.model.c_str());
    scene::Frame f;
    f.name = io::flatten_frame_name(im.name, '_');
    f.image_path = (fs::path(o.images) / im.name).string();
    f.camera_to_world = im.camera_to_world;
    f.K = cam.K;
    f.principal_point_is_centre = false;
    (is_test[i] ? test : train).frames.push_back(std::move(f));
    if (!is_test[i]) train_image.push_back(static_cast<int32_t>(i));
  }
  if (train.frames.empty()) fail(ErrorCode::InvalidArgument, "prepare colmap: every image of " + model.path + " is a test image");
  const scene::SfmModel sfm = sfm_for_frames(model, train_image, train);
  std::vector<std::pair<std::string, const scene::Dataset*>> splits = {{"train", &train}};
  if (!test.frames.empty()) splits.emplace_back("test", &test);
  return write_splits(o, "COLMAP model " + model.path, splits, {o.in, o.images}, &sfm);
}

CLI::App* add_common(CLI::App* cmd, PrepareOptions& o, bool images) {
  cmd->add_option("out", o.out, "Output folder (must be empty or new, unless --force)")->required();
  cmd->add_flag("--force", o.force, "Replace a non-empty output folder");
  if (images) {
    cmd->add_flag("--copy", o.copy, "Copy the images (default: relative symbolic links)");
    cmd->add_flag("--absolute-links", o.absolute_links, "Link the images by absolute path");
  }
  return cmd;
}

}  // namespace

void add_prepare_command(CLI::App& app, const GlobalOptions&, int& code) {
  CLI::App* prepare = app.add_subcommand("prepare", "Convert a dataset into the ACE layout (and SfM models for --sfm)");
  prepare->require_subcommand(1);
  auto o = std::make_shared<PrepareOptions>();
  auto run = [&code, o](int (*body)(const PrepareOptions&)) {
    return [&code, o, body] { code = run_guarded([&] { return body(*o); }); };
  };

  CLI::App* seven = prepare->add_subcommand("7scenes", "Microsoft 7-Scenes scene folder (seq-XX/, TrainSplit.txt, TestSplit.txt) -> OUT/train, OUT/test");
  seven->add_option("scene", o->in, "The scene folder as downloaded (e.g. chess/)")->required();
  add_common(seven, *o, true)->callback(run(prepare_7scenes));

  CLI::App* twelve = prepare->add_subcommand("12scenes", "Stanford 12-Scenes scene folder (data/, info.txt, split.txt) -> OUT/train, OUT/test");
  twelve->add_option("scene", o->in, "The scene folder as downloaded (e.g. apt1/kitchen/)")->required();
  add_common(twelve, *o, true);
  twelve->add_flag("--full-k", o->full_k, "Write info.txt's full K (default: as DSAC*/ACE, the mean focal at the image centre)");
  twelve->callback(run(prepare_12scenes));

  CLI::App* cam = prepare->add_subcommand("cambridge", "Cambridge Landmarks scene (dataset_train.txt, dataset_test.txt, reconstruction.nvm) -> OUT/train (+ sfm/), OUT/test");
  cam->add_option("scene", o->in, "The scene folder (e.g. KingsCollege/)")->required();
  add_common(cam, *o, true)->callback(run(prepare_cambridge));

  CLI::App* known = prepare->add_subcommand("colmap-known-poses", "COLMAP text model of an ACE split's cameras and poses, no points (point_triangulator's input)");
  known->add_option("split", o->in, "ACE split folder (rgb/, poses/, calibration/)")->required();
  add_common(known, *o, false);
  known->add_option("--image-ids", o->image_ids, "File of 'IMAGE_ID NAME' lines: COLMAP's database ids (default 1, 2, ... by name)");
  known->add_option("--image-list", o->image_list, "Also write the image names, one per line, to this file (feature_extractor --image_list_path)");
  known->callback(run(prepare_known_poses));

  CLI::App* colmap = prepare->add_subcommand("colmap", "COLMAP sparse model + its images (a phone capture) -> OUT/train (+ sfm/), OUT/test");
  colmap->add_option("model", o->in, "COLMAP model folder (cameras, images, points3D as .bin or .txt)")->required();
  colmap->add_option("images", o->images, "The folder the model's image names are relative to")->required();
  add_common(colmap, *o, true);
  colmap->add_option("--test-list", o->test_list, "File naming the query images (one model image name per line)");
  colmap->add_option("--test-every", o->test_every, "Every Nth image (by name) is a query")->check(CLI::PositiveNumber);
  colmap->callback(run(prepare_colmap));

  add_prepare_folds_command(prepare, code);
}

}  // namespace focustune::cli
