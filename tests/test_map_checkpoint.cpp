// `map --checkpoint` (MapOptions::checkpoint): a training stopped partway and resumed from its
// checkpoint writes the very map, bit for bit, that an uninterrupted run writes, for one head and
// across the heads of a clustered map, also when resumed twice; a checkpoint from other
// settings or whose buffer refills differently is refused by name; the command keeps the
// progress on SIGINT and the same command line finishes the job.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "cli_runner.h"
#include "common/version.h"
#include "expect_error.h"
#include "map/map_file.h"
#include "mapping/checkpoint.h"
#include "tiny_map.h"
#include "jobs/map_job.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

class MapCheckpointTest : public TinyMapTest {
 protected:
  // The map an uninterrupted run writes with these options, as bytes.
  std::string uninterrupted(mapping::MapOptions o) { return uninterrupted(ctx(), o); }
  std::string uninterrupted(gpu::Context& c, mapping::MapOptions o) {
    o.out = scene_.root + "/uninterrupted.map";
    if (!o.debug.dir.empty()) o.debug.dir += "-uninterrupted";
    jobs::map_scene(c, o).mapping;
    return read_bytes(o.out);
  }
  // Runs `o` until `stop_at` training iterations (over all heads) are done; expects the stop.
  void run_until(mapping::MapOptions o, uint64_t stop_at) { run_until(ctx(), o, stop_at); }
  void run_until(gpu::Context& c, mapping::MapOptions o, uint64_t stop_at) {
    uint64_t done = 0;
    o.progress = [&](const mapping::MapProgress& p) {
      if (p.phase == mapping::MapProgress::Phase::Train) done = p.done;
    };
    o.stop_requested = [&] { return done >= stop_at; };
    const std::string e = error_of([&] { jobs::map_scene(c, o).mapping; }, ErrorCode::Interrupted);
    EXPECT_NE(e.find("the progress is kept in " + o.checkpoint.file), std::string::npos) << e;
    EXPECT_FALSE(fs::exists(o.out)) << "an interrupted run wrote its map";
    EXPECT_TRUE(fs::exists(o.checkpoint.file));
  }
};

TEST_F(MapCheckpointTest, ResumedTrainingWritesTheUninterruptedMap) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.training.epochs = 4;  // 7 iterations per epoch
  o.debug.dir = scene_.root + "/debug";
  o.debug.visits = 0;
  const std::string expected = uninterrupted(o);
  const uint64_t iterations = 4 * (2000 / 256);

  o.checkpoint.file = scene_.root + "/tiny.ckpt";
  o.checkpoint.every_seconds = 1e9;  // only the stop writes one
  run_until(o, 5);
  mapping::MapCheckpoint ck = mapping::read_checkpoint(o.checkpoint.file);
  ASSERT_EQ(ck.heads.size(), 1u);
  EXPECT_EQ(ck.heads[0].history.iterations(), 5u);
  EXPECT_EQ(ck.buffer_hashes.size(), 1u);
  EXPECT_EQ(ck.settings.at("epochs"), "4");

  // Resumed once, stopped again in another epoch, every iteration checkpointed this time.
  o.checkpoint.every_seconds = 0;
  run_until(o, 17);
  ck = mapping::read_checkpoint(o.checkpoint.file);
  EXPECT_EQ(ck.heads.at(0).history.iterations(), 17u);
  EXPECT_GT(ck.train_seconds, 0.0);

  const mapping::MapStats st = jobs::map_scene(ctx(), o).mapping;
  EXPECT_EQ(st.resumed_iterations, 17u);
  EXPECT_EQ(st.iterations, iterations);
  EXPECT_TRUE(read_bytes(o.out) == expected) << "the resumed map differs from the uninterrupted one";
  EXPECT_FALSE(fs::exists(o.checkpoint.file)) << "the checkpoint outlived the map";
  // The training table holds every iteration, the resumed ones from the checkpoint.
  EXPECT_EQ(read_bytes(o.debug.dir + "/training.tsv"), read_bytes(o.debug.dir + "-uninterrupted/training.tsv"));
}

// --fit-buffer under a memory limit: the resume, on a context with more memory free, keeps the
// capacity the run trained on (from the checkpoint) instead of fitting anew, so its buffer
// refills as before and the map is the uninterrupted one. Refitting would allocate more
// instances and the checkpoint would be refused over buffer_capacity.
TEST_F(MapCheckpointTest, FitBufferResumeKeepsTheCapacityItTrainedOn) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.fill.buffer = 1000000;
  o.fill.fit_buffer = true;
  o.fill.max_passes = 2;  // the fill stops long before the fitted capacity: seconds
  gpu::ContextOptions small_options, large_options;
  small_options.memory_limit = 48ull << 20;
  large_options.memory_limit = 64ull << 20;
  gpu::Context small(small_options);
  const std::string expected = uninterrupted(small, o);
  const uint64_t fitted = std::stoull(map::read_map(scene_.root + "/uninterrupted.map").metadata.at("buffer"));
  ASSERT_LT(fitted, o.fill.buffer) << "48 MiB should not hold a million instances";

  o.checkpoint.file = scene_.root + "/fit.ckpt";
  o.checkpoint.every_seconds = 1e9;
  run_until(small, o, 3);
  EXPECT_EQ(mapping::read_checkpoint(o.checkpoint.file).settings.at("buffer_capacity"), std::to_string(fitted));
  gpu::Context large(large_options);
  const mapping::MapStats st = jobs::map_scene(large, o).mapping;
  EXPECT_EQ(st.buffer_capacity, fitted);
  EXPECT_EQ(st.resumed_iterations, 3u);
  EXPECT_TRUE(read_bytes(o.out) == expected) << "the resumed map differs from the uninterrupted one";
  EXPECT_EQ(small.validation_message_count() + large.validation_message_count(), 0u);
}

TEST_F(MapCheckpointTest, ClusteredMapResumesInItsSecondHead) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.clusters = 2;
  const std::string expected = uninterrupted(o);
  o.checkpoint.file = scene_.root + "/clusters.ckpt";
  run_until(o, 14 + 3);  // each head: 2000 / 256 = 7 iterations x 2 epochs
  const mapping::MapCheckpoint ck = mapping::read_checkpoint(o.checkpoint.file);
  ASSERT_EQ(ck.heads.size(), 2u);
  EXPECT_EQ(ck.heads[0].history.iterations(), 14u);
  EXPECT_EQ(ck.heads[1].history.iterations(), 3u);
  EXPECT_EQ(ck.buffer_hashes.size(), 2u);
  EXPECT_NE(ck.buffer_hashes[0], ck.buffer_hashes[1]);
  const mapping::MapStats st = jobs::map_scene(ctx(), o).mapping;
  EXPECT_EQ(st.resumed_iterations, 17u);
  EXPECT_TRUE(read_bytes(o.out) == expected) << "the resumed clustered map differs from the uninterrupted one";

  // Stopped exactly between the heads: the second has not begun.
  fs::remove(o.out);
  run_until(o, 14);
  const mapping::MapCheckpoint between = mapping::read_checkpoint(o.checkpoint.file);
  ASSERT_EQ(between.heads.size(), 2u);
  EXPECT_EQ(between.heads[0].history.iterations(), 14u);
  EXPECT_EQ(between.heads[1].history.iterations(), 0u);
  EXPECT_EQ(jobs::map_scene(ctx(), o).mapping.resumed_iterations, 14u);
  EXPECT_TRUE(read_bytes(o.out) == expected) << "resumed between the heads, the clustered map differs";
}

TEST_F(MapCheckpointTest, CheckpointOfOtherSettingsOrAnotherBufferIsRefused) {
  mapping::MapOptions o = tiny_map_options(scene_, weights_);
  o.checkpoint.file = scene_.root + "/refused.ckpt";
  run_until(o, 3);

  mapping::MapOptions other = o;
  other.training.max_lr = 0.001;
  std::string e = error_of([&] { jobs::map_scene(ctx(), other).mapping; }, ErrorCode::InvalidArgument);
  EXPECT_NE(e.find(o.checkpoint.file + " was written by a run with max_lr = 0.0050000000000000001, this run has "
                                  "0.001"),
            std::string::npos)
      << e;
  EXPECT_TRUE(fs::exists(o.checkpoint.file)) << "a refused checkpoint must stay";

  // Written by another build of focustune.
  mapping::MapCheckpoint ck = mapping::read_checkpoint(o.checkpoint.file);
  EXPECT_EQ(ck.settings.at("focustune"), version_string());
  const mapping::MapCheckpoint as_written = ck;
  ck.settings["focustune"] = "0.1.0 (0000000)";
  mapping::write_checkpoint(o.checkpoint.file, ck);
  e = error_of([&] { jobs::map_scene(ctx(), o).mapping; }, ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("was written by a run with focustune = 0.1.0 (0000000), this run has " +
                   std::string(version_string()) + ": resume with the build that wrote it"),
            std::string::npos)
      << e;
  ck = as_written;

  // Same settings, but the saved buffer hash is not what the fill gives here.
  ck.buffer_hashes[0] ^= 1;
  mapping::write_checkpoint(o.checkpoint.file, ck);
  e = error_of([&] { jobs::map_scene(ctx(), o).mapping; }, ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("filled differently from the run that wrote " + o.checkpoint.file), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(o.out));

  // A head of another size (a checkpoint of another build's head layout, say).
  ck.buffer_hashes[0] ^= 1;
  ck.heads[0].state.params.pop_back();
  ck.heads[0].state.m.pop_back();
  ck.heads[0].state.v.pop_back();
  mapping::write_checkpoint(o.checkpoint.file, ck);
  e = error_of([&] { jobs::map_scene(ctx(), o).mapping; }, ErrorCode::Format);
  EXPECT_NE(e.find(o.checkpoint.file + ": head 0 holds"), std::string::npos) << e;
  EXPECT_NE(e.find("delete it to start over"), std::string::npos) << e;

  write_bytes(o.checkpoint.file, read_bytes(o.checkpoint.file).substr(0, 100));
  e = error_of([&] { jobs::map_scene(ctx(), o).mapping; }, ErrorCode::Format);
  EXPECT_NE(e.find(o.checkpoint.file + ": checksum mismatch"), std::string::npos) << e;
}

// The command: Ctrl-C during the training keeps the progress and says so (exit 130), the same
// command line goes on from it, says so, and finishes with the checkpoint gone.
TEST_F(MapCheckpointTest, CommandKeepsProgressOnSigintAndTheSameCommandFinishes) {
  const std::string map = scene_.root + "/cli.map", ckpt = scene_.root + "/cli.ckpt", json = scene_.root + "/cli.json";
  // 700 iterations: long enough to be caught in training. The first run checkpoints every
  // iteration, so the file appears with the first; the interval is not a setting a resume must keep.
  const std::string cmd = std::string(FOCUSTUNE_CLI_PATH) + " --shared " + shared_root() + " map " + scene_.train() +
                          " " + map + " --sfm " + scene_.sfm() +
                          " --height 48 --buffer 2000 --samples-per-image 64 --epochs 100 --batch 256 --head-width 16"
                          " --checkpoint " + ckpt + " --json " + json;
  const CliRun first = run_shell("( " + cmd + " --checkpoint-every 0 & pid=$!; for i in $(seq 2400); do [ -f " + ckpt +
                                 " ] && break; sleep 0.05; done; kill -INT $pid; wait $pid; echo \"rc=$?\" )");
  EXPECT_NE(first.output.find("rc=130"), std::string::npos) << first.output;
  EXPECT_NE(first.output.find("the progress is kept in " + ckpt + ", and the same command goes on from there"),
            std::string::npos)
      << first.output;
  EXPECT_FALSE(fs::exists(map));
  ASSERT_TRUE(fs::exists(ckpt));
  const uint64_t kept = mapping::read_checkpoint(ckpt).heads.at(0).history.iterations();
  EXPECT_GT(kept, 0u);
  EXPECT_LT(kept, 100u * 7);

  const CliRun second = run_shell(cmd);
  EXPECT_EQ(second.code, 0) << second.output;
  EXPECT_NE(second.output.find("going on from " + ckpt), std::string::npos) << second.output;
  EXPECT_NE(read_bytes(json).find("\"resumed_iterations\": " + std::to_string(kept)), std::string::npos)
      << read_bytes(json);
  EXPECT_NE(read_bytes(json).find("\"focustune\": \"" + std::string(version_string()) + "\""), std::string::npos)
      << "the stats name the build";
  EXPECT_TRUE(fs::exists(map));
  EXPECT_FALSE(fs::exists(ckpt));
}

}  // namespace
}  // namespace focustune::test
