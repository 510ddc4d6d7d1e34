// Plans, parts and the merge (mapping/map_plan.h, mapping/merge_parts.h): the part maps of a plan,
// each mapped alone, merge into the very file `--clusters N` writes in one process, and a part
// resumes from its checkpoint as a Slurm requeue needs; the plan file reads back what was
// written and refuses edits, newer versions and damage by name; a plan's settings win over the
// defaults and refuse a contradicting flag; a changed scene is refused; and the merge refuses
// every mismatch of its parts by name, writing nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_runner.h"
#include "common/error.h"
#include "common/number_text.h"
#include "expect_error.h"
#include "head/head_spec.h"
#include "jobs/map_job.h"
#include "jobs/plan_job.h"
#include "map/map_file.h"
#include "mapping/checkpoint.h"
#include "mapping/map_plan.h"
#include "mapping/map_settings.h"
#include "mapping/merge_parts.h"
#include "mapping/scene_map.h"
#include "test_files.h"
#include "tiny_map.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

// Six cameras on two well-separated rows, so that two clusters are three and three.
mapping::MapInputs six_frames(uint32_t clusters) {
  scene::Dataset d;
  d.root = "six/train";
  for (int i = 0; i < 6; ++i) {
    scene::Frame f;
    f.name = "frame-" + std::to_string(i) + ".png";
    f.camera_to_world.topRightCorner<3, 1>() = Eigen::Vector3d(0.1 * i, i < 3 ? 0.0 : 5.0, 0.3);
    f.K = {500, 500, 320, 240};
    d.frames.push_back(f);
  }
  return mapping::make_map_inputs(d, [](uint32_t) { return image::RgbaImage{}; }, std::nullopt, {}, clusters, 2089,
                                  "six");
}

mapping::MapPlan six_frame_plan(mapping::MapOptions o = {}) {
  o.clusters = 2;
  o.sampling.mode = mapping::SamplingMode::Uniform;
  o.training.epochs = 7;
  return mapping::make_map_plan(o, six_frames(2), 1234);
}

std::string write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

TEST(MapPlan, FileReadsBackWhatWasWritten) {
  const mapping::MapPlan p = six_frame_plan();
  EXPECT_EQ(p.clustering.sizes, (std::vector<uint32_t>{3, 3}));
  const std::string path = temp_path("plan_roundtrip.txt");
  mapping::write_map_plan(path, p);
  const mapping::MapPlan q = mapping::read_map_plan(path);
  EXPECT_EQ(q.id, p.id);
  EXPECT_EQ(q.settings, p.settings);
  EXPECT_EQ(q.settings.at("epochs"), "7");
  EXPECT_EQ(q.settings.at("clusters"), "2");
  EXPECT_EQ(q.settings.count("radius"), 0u) << "a setting that does not apply (uniform sampling) is not planned";
  EXPECT_EQ(q.frames, p.frames);
  EXPECT_EQ(q.clustering.cluster_of, p.clustering.cluster_of);
  EXPECT_EQ(q.clustering.sizes, p.clustering.sizes);
  for (size_t c = 0; c < 2; ++c) EXPECT_EQ(q.clustering.means[c], p.clustering.means[c]) << "means keep every bit";
  EXPECT_EQ(q.scene_fingerprint, p.scene_fingerprint);
  EXPECT_EQ(q.backbone_hash, 1234u);
  // Another seed or other settings: another plan.
  mapping::MapOptions o;
  o.seed = 7;
  EXPECT_NE(six_frame_plan(o).id, p.id);
  o.seed = 2089;
  o.training.batch = 100;
  EXPECT_NE(six_frame_plan(o).id, p.id);
  EXPECT_EQ(six_frame_plan().id, p.id);
  fs::remove(path);
}

TEST(MapPlan, EditedNewerOrDamagedFilesAreRefusedByName) {
  const std::string path = temp_path("plan_damaged.txt");
  mapping::write_map_plan(path, six_frame_plan());
  const std::string good = read_bytes(path);
  const auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    return write_text(path, t.replace(at, from.size(), to));
  };
  std::string e = error_of([&] { mapping::read_map_plan(replaced("setting epochs 7", "setting epochs 9")); });
  EXPECT_NE(e.find(path + ": its content does not hash to its id"), std::string::npos) << e;
  e = error_of([&] { mapping::read_map_plan(replaced("focustune-plan 1", "focustune-plan 2")); });
  EXPECT_NE(e.find("plan version 2 is newer"), std::string::npos) << e;
  e = error_of([&] { mapping::read_map_plan(replaced("frames 6", "frames 7")); });
  EXPECT_NE(e.find("lists 6 frames, says 7"), std::string::npos) << e;
  const std::string fifth = "frame " + std::to_string(six_frame_plan().clustering.cluster_of[5]) + " frame-5.png";
  e = error_of([&] { mapping::read_map_plan(replaced(fifth, "frame 2 frame-5.png")); });
  EXPECT_NE(e.find("frame in cluster 2 of 2"), std::string::npos) << e;
  e = error_of([&] { mapping::read_map_plan(write_text(path, "FTMAP\n")); });
  EXPECT_NE(e.find(path + ":1: not a focustune plan"), std::string::npos) << e;
  e = error_of([&] { mapping::read_map_plan(write_text(path, good.substr(0, good.size() / 2))); });
  EXPECT_FALSE(e.empty());
  e = error_of([&] { mapping::read_map_plan(temp_path("no_such_plan.txt")); }, ErrorCode::Io);
  EXPECT_NE(e.find("no_such_plan.txt"), std::string::npos) << e;
  fs::remove(path);
}

TEST(MapPlan, ItsSettingsWinAndAContradictingFlagIsRefused) {
  const mapping::MapPlan p = six_frame_plan();
  mapping::MapOptions o;
  mapping::apply_plan_settings(p, "p.txt", {}, o);
  EXPECT_EQ(o.training.epochs, 7u);
  EXPECT_EQ(o.clusters, 2u);
  EXPECT_EQ(o.sampling.mode, mapping::SamplingMode::Uniform);
  mapping::MapOptions same;
  same.training.epochs = 7;
  mapping::apply_plan_settings(p, "p.txt", {"epochs"}, same);  // the same value given: fine
  mapping::MapOptions other;
  other.training.epochs = 9;
  const std::string e =
      error_of([&] { mapping::apply_plan_settings(p, "p.txt", {"epochs"}, other); }, ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("--epochs 9 differs from p.txt's 7"), std::string::npos) << e;
  mapping::MapPlan unknown = p;
  unknown.settings["warp_speed"] = "9";
  EXPECT_NE(error_of([&] { mapping::apply_plan_settings(unknown, "p.txt", {}, o); }).find("warp_speed"),
            std::string::npos);
}

TEST(MapPlan, AChangedSceneIsRefused) {
  const mapping::MapPlan p = six_frame_plan();
  mapping::MapInputs in = six_frames(2);
  mapping::use_plan_clustering(p, "p.txt", in);
  EXPECT_EQ(in.plan_id, p.id);
  EXPECT_EQ(in.clustering.cluster_of, p.clustering.cluster_of);

  mapping::MapInputs moved = six_frames(2);
  moved.frames.frames[4].camera_to_world(0, 3) += 1e-9;
  std::string e = error_of([&] { mapping::use_plan_clustering(p, "p.txt", moved); }, ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("the scene changed since p.txt was made"), std::string::npos) << e;
  mapping::MapInputs renamed = six_frames(2);
  renamed.frames.frames[2].name = "frame-2b.png";
  e = error_of([&] { mapping::use_plan_clustering(p, "p.txt", renamed); }, ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("mapping frame 2 of six/train is frame-2b.png, in p.txt it is frame-2.png"), std::string::npos)
      << e;
  mapping::MapInputs fewer = six_frames(2);
  fewer.frames.frames.pop_back();
  e = error_of([&] { mapping::use_plan_clustering(p, "p.txt", fewer); }, ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("has 5 mapping frames, p.txt was made of 6"), std::string::npos) << e;
}

// A part map as map_scene writes one, in memory: one head, the settings, its stats and part keys.
mapping::NamedPart fake_part(const mapping::MapPlan& plan, uint32_t cluster, const std::string& name) {
  map::Map m;
  head::HeadSpec spec;
  spec.width = 16;
  m.clusters.push_back(head::init_head(spec, 10 + cluster));
  m.backbone = "xfeat";
  m.backbone_hash = plan.backbone_hash;
  m.metadata = {{"epochs", "7"}, {"batch", std::to_string(100 + cluster)}, {"clusters", "2"}};
  m.metadata["images"] = "3";
  m.metadata["visits"] = std::to_string(10 + cluster);
  m.metadata["instances"] = "500";
  m.metadata["iterations"] = "40";
  m.metadata["allowed_cells"] = "0.5";
  m.metadata["final_loss"] = "0.1";
  m.metadata[mapping::part_key::kPlan] = plan.id;
  m.metadata[mapping::part_key::kCluster] = std::to_string(cluster);
  m.metadata[mapping::part_key::kCells] = std::to_string(1000 * (cluster + 1));
  m.metadata[mapping::part_key::kAllowedCells] = "700";
  m.metadata[mapping::part_key::kFinalLoss] = cluster == 0 ? "0.10000000000000001" : "0.29999999999999999";
  m.metadata[mapping::part_key::kMadeBy] = "test";
  m.metadata[mapping::part_key::kDevice] = "cpu";
  return {name, m};
}

TEST(MergeParts, SumsTheStatsInClusterOrderAndKeepsTheLastHeadsBatch) {
  const mapping::MapPlan plan = six_frame_plan();
  mapping::MergeStats st;
  const map::Map m =
      mapping::merge_parts(plan, "p.txt", {fake_part(plan, 1, "b.map"), fake_part(plan, 0, "a.map")}, &st);
  ASSERT_EQ(m.clusters.size(), 2u);
  EXPECT_EQ(m.clusters[0].layers[0].weight, head::init_head(m.clusters[0].spec, 10).layers[0].weight);
  EXPECT_EQ(m.metadata.at("images"), "6");
  EXPECT_EQ(m.metadata.at("visits"), "21");
  EXPECT_EQ(m.metadata.at("instances"), "1000");
  EXPECT_EQ(m.metadata.at("iterations"), "80");
  EXPECT_EQ(m.metadata.at("allowed_cells"), number_text(1400.0 / 3000.0));
  EXPECT_EQ(m.metadata.at("final_loss"), number_text(0.1 / 2 + 0.3 / 2));
  EXPECT_EQ(m.metadata.at("batch"), "101");
  for (const auto& [k, v] : m.metadata) EXPECT_NE(k.rfind("part_", 0), 0u) << k << " left in the merged map";
  EXPECT_EQ(st.devices, std::vector<std::string>{"cpu"});
}

TEST(MergeParts, EachMismatchIsRefusedByNameAndNothingIsWritten) {
  const mapping::MapPlan plan = six_frame_plan();
  const auto refused = [&](std::vector<mapping::NamedPart> parts, const std::string& expected) {
    const std::string e =
        error_of([&] { mapping::merge_parts(plan, "p.txt", std::move(parts)); }, ErrorCode::InvalidArgument);
    EXPECT_NE(e.find(expected), std::string::npos) << e;
  };
  refused({fake_part(plan, 0, "a.map")}, "no part of cluster 1 was given");
  refused({fake_part(plan, 0, "a.map"), fake_part(plan, 0, "c.map")}, "c.map is cluster 0, as a.map is");
  mapping::MapPlan other = plan;
  other.id = "0123456789abcdef";
  refused({fake_part(plan, 0, "a.map"), fake_part(other, 1, "b.map")}, "b.map is a part of plan 0123456789abcdef");
  refused({fake_part(plan, 0, "a.map"), fake_part(plan, 2, "b.map")}, "b.map is cluster 2, but p.txt has 2 clusters");
  mapping::NamedPart weights = fake_part(plan, 1, "b.map");
  weights.map.backbone_hash = 99;
  refused({fake_part(plan, 0, "a.map"), weights}, "b.map was mapped with other xfeat weights (hash 99)");
  mapping::NamedPart backbone = fake_part(plan, 1, "b.map");
  backbone.map.backbone = "ace";
  refused({fake_part(plan, 0, "a.map"), backbone}, "b.map was mapped with backbone ace, p.txt says xfeat");
  mapping::NamedPart epochs = fake_part(plan, 1, "b.map");
  epochs.map.metadata["epochs"] = "8";
  refused({fake_part(plan, 0, "a.map"), epochs}, "b.map differs from a.map in its setting epochs (8 vs 7)");
  mapping::NamedPart height = fake_part(plan, 1, "b.map");
  height.map.image_height = 240;
  refused({fake_part(plan, 0, "a.map"), height}, "b.map differs from a.map in its image height (240 vs 480)");
  mapping::NamedPart whole = fake_part(plan, 1, "whole.map");
  whole.map.metadata.erase(mapping::part_key::kPlan);
  refused({fake_part(plan, 0, "a.map"), whole}, "whole.map is not a part map");

  // Through the files: the map is not written, an existing one is left as it was.
  const std::string dir = temp_path("merge_refused");
  fs::create_directories(dir);
  mapping::write_map_plan(dir + "/plan.txt", plan);
  map::write_map(dir + "/a.map", fake_part(plan, 0, "a").map);
  map::write_map(dir + "/b.map", weights.map);
  write_text(dir + "/out.map", "old");
  error_of([&] { jobs::merge_part_files(dir + "/plan.txt", {dir + "/a.map", dir + "/b.map"}, dir + "/out.map"); },
           ErrorCode::InvalidArgument);
  EXPECT_EQ(read_bytes(dir + "/out.map"), "old");
  map::write_map(dir + "/b.map", fake_part(plan, 1, "b").map);
  jobs::merge_part_files(dir + "/plan.txt", {dir + "/b.map", dir + "/a.map"}, dir + "/out.map");
  EXPECT_EQ(map::read_map(dir + "/out.map").clusters.size(), 2u);
  fs::remove_all(dir);
}

class MapPartsTest : public TinyMapTest {
 protected:
  // Cluster `c` of `plan_path` mapped alone into `out`, as `map --plan --cluster` does.
  void map_part(mapping::MapOptions o, const std::string& plan_path, uint32_t c, const std::string& out) {
    const mapping::MapPlan plan = mapping::read_map_plan(plan_path);
    o.part = {plan_path, c};
    o.out = out;
    mapping::apply_plan_settings(plan, plan_path, {}, o);
    jobs::map_scene(ctx(), o, &plan);
  }
};

TEST_F(MapPartsTest, PartsMergeIntoTheOneProcessMapBitForBit) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.clusters = 2;
  o.out = scene_.root + "/whole.map";
  jobs::map_scene(ctx(), o);
  const std::string plan_path = scene_.root + "/plan.txt";
  const mapping::MapPlan plan = jobs::plan_scene(o, plan_path);
  mapping::MapOptions defaults;  // the plan, not these, decides the settings
  defaults.input = o.input;
  defaults.backbone.weights = weights_;
  map_part(defaults, plan_path, 1, scene_.root + "/part1.map");
  map_part(defaults, plan_path, 0, scene_.root + "/part0.map");
  const map::Map part = map::read_map(scene_.root + "/part1.map");
  EXPECT_EQ(part.metadata.at(mapping::part_key::kPlan), plan.id);
  EXPECT_EQ(part.metadata.at(mapping::part_key::kCluster), "1");
  EXPECT_EQ(part.clusters.size(), 1u);
  EXPECT_EQ(part.views.size(), 1u) << "a part keeps its cluster's mapping views";
  jobs::merge_part_files(plan_path, {scene_.root + "/part1.map", scene_.root + "/part0.map"},
                         scene_.root + "/merged.map");
  EXPECT_TRUE(read_bytes(scene_.root + "/merged.map") == read_bytes(o.out))
      << "the merged parts differ from the one-process map";
  EXPECT_EQ(ctx().validation_message_count(), 0u);
}

TEST_F(MapPartsTest, APartGoesOnFromItsCheckpointAndRefusesAnotherClustersCheckpoint) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.clusters = 2;
  const std::string plan_path = scene_.root + "/plan.txt";
  jobs::plan_scene(o, plan_path);
  map_part(o, plan_path, 1, scene_.root + "/uninterrupted.map");

  o.checkpoint.file = scene_.root + "/part.ckpt";
  o.checkpoint.every_seconds = 0;
  uint64_t done = 0;
  mapping::MapOptions stopping = o;
  stopping.progress = [&](const mapping::MapProgress& p) {
    if (p.phase == mapping::MapProgress::Phase::Train) done = p.done;
  };
  stopping.stop_requested = [&] { return done >= 3; };
  error_of([&] { map_part(stopping, plan_path, 1, scene_.root + "/part1.map"); }, ErrorCode::Interrupted);
  ASSERT_TRUE(fs::exists(o.checkpoint.file));
  EXPECT_FALSE(fs::exists(scene_.root + "/part1.map"));
  EXPECT_EQ(mapping::read_checkpoint(o.checkpoint.file).heads.size(), 1u);
  // Cluster 0 cannot go on from cluster 1's progress.
  const std::string e =
      error_of([&] { map_part(o, plan_path, 0, scene_.root + "/part0.map"); }, ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("part"), std::string::npos) << e;
  map_part(o, plan_path, 1, scene_.root + "/part1.map");
  EXPECT_TRUE(read_bytes(scene_.root + "/part1.map") == read_bytes(scene_.root + "/uninterrupted.map"))
      << "the resumed part differs from the uninterrupted one";
  EXPECT_FALSE(fs::exists(o.checkpoint.file));
  EXPECT_EQ(ctx().validation_message_count(), 0u);
}

// The commands as a user meets them: exit 3 with the file and the problem named, nothing written.
TEST_F(MapPartsTest, CommandsNameTheProblemAndWriteNothing) {
  const std::string plan = scene_.root + "/plan.txt", shared = " --weights " + weights_;
  const std::string flags = " --sfm " + scene_.sfm() + " --height 48 --buffer 2000 --samples-per-image 64 --epochs 2 "
                            "--batch 256 --head-width 16 --clusters 2 -q";
  CliRun r = run_cli("plan " + scene_.root + "/no_such_train " + plan + flags + shared);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("no_such_train"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(plan));
  r = run_cli("plan " + scene_.train() + " " + plan + flags + shared);
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string part = scene_.root + "/part0.map";
  r = run_cli("map " + scene_.train() + " " + part + " --plan " + plan + shared + " --sfm " + scene_.sfm() + " -q");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("needs --cluster I"), std::string::npos) << r.output;
  r = run_cli("map " + scene_.train() + " " + part + " --plan " + plan + " --cluster 0 --epochs 3" + shared +
              " --sfm " + scene_.sfm() + " -q");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("--epochs 3 differs from " + plan + "'s 2"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(part));
  // A hand-edited plan.
  std::string text = read_bytes(plan);
  text.replace(text.find("setting epochs 2"), 16, "setting epochs 5");
  const std::string edited = write_text(scene_.root + "/edited.txt", text);
  r = run_cli("map " + scene_.train() + " " + part + " --plan " + edited + " --cluster 0" + shared + " --sfm " +
              scene_.sfm() + " -q");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find(edited + ": its content does not hash to its id"), std::string::npos) << r.output;
  r = run_cli("map " + scene_.train() + " " + part + " --plan " + plan + " --cluster 0" + shared + " --sfm " +
              scene_.sfm() + " -q");
  ASSERT_EQ(r.code, 0) << r.output;
  const std::string out = scene_.root + "/merged.map";
  r = run_cli("merge " + plan + " " + part + " " + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("no part of cluster 1 was given; nothing was written"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  r = run_cli("merge " + plan + " " + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("give the part maps and then the map to write"), std::string::npos) << r.output;
  r = run_cli("merge " + plan + " " + scene_.root + "/no_such_part.map " + out);
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_NE(r.output.find("no_such_part.map"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace focustune::test
