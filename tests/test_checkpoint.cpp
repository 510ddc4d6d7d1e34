// The training checkpoint file (mapping/checkpoint.h): what is written reads back exactly, and a
// damaged, foreign or newer file is refused with its name and what is wrong. The resume itself,
// bit-identical to an uninterrupted run, is in test_map_checkpoint.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "expect_error.h"
#include "fuzz/checksum_fixup.h"
#include "mapping/checkpoint.h"
#include "mapping/resume.h"
#include "test_files.h"

namespace focustune::test {
namespace {

mapping::MapCheckpoint sample_checkpoint() {
  mapping::MapCheckpoint c;
  c.settings = {{"batch", "5120"}, {"max_lr", "0.0050000000000000001"}, {"sampling", "focus"}};
  c.buffer_hashes = {0x0123456789abcdefull, 42};
  c.train_seconds = 1234.5;
  train::TrainingProgress done, partway;
  done.history.loss = {19.5, 12.25, 3.5};
  done.history.valid = {0.0, 0.5, 0.75};
  done.state.params = {1.5f, -2.0f, 3.25f};
  done.state.m = {0.1f, 0.2f, 0.3f};
  done.state.v = {1e-8f, 2e-8f, 3e-8f};
  partway.history.loss = {18.0, std::numeric_limits<double>::quiet_NaN()};  // a loss may be NaN
  partway.history.valid = {0.0, 0.125};
  partway.state.params = {7.0f, 8.0f, 9.0f};
  partway.state.m = {0.0f, 0.0f, 0.0f};
  partway.state.v = {0.0f, 0.0f, 0.0f};
  c.heads = {done, partway};
  return c;
}

// The checksum as write_checkpoint computes it, after a test edits bytes on purpose.
std::string with_checksum(const std::string& b) {
  return fuzz::with_checksum(reinterpret_cast<const uint8_t*>(b.data()), b.size());
}

TEST(Checkpoint, ReadsBackWhatWasWritten) {
  const std::string path = temp_path("roundtrip.ckpt");
  const mapping::MapCheckpoint c = sample_checkpoint();
  mapping::write_checkpoint(path, c);
  const mapping::MapCheckpoint r = mapping::read_checkpoint(path);
  EXPECT_EQ(r.settings, c.settings);
  EXPECT_EQ(r.buffer_hashes, c.buffer_hashes);
  EXPECT_EQ(r.train_seconds, 1234.5);
  ASSERT_EQ(r.heads.size(), 2u);
  EXPECT_EQ(r.heads[0].history.loss, c.heads[0].history.loss);
  EXPECT_EQ(r.heads[0].history.valid, c.heads[0].history.valid);
  EXPECT_EQ(r.heads[0].state.params, c.heads[0].state.params);
  EXPECT_EQ(r.heads[0].state.m, c.heads[0].state.m);
  EXPECT_EQ(r.heads[0].state.v, c.heads[0].state.v);
  EXPECT_EQ(r.heads[1].history.loss[0], 18.0);
  EXPECT_TRUE(std::isnan(r.heads[1].history.loss[1]));
  EXPECT_EQ(r.heads[1].history.iterations(), 2u);
  // Header (8 + 4), 3 settings, 2 hashes, seconds, head count, 2 heads of 5 arrays, checksum.
  size_t settings = 4;
  for (const auto& [k, v] : c.settings) settings += 8 + k.size() + v.size();
  const size_t heads = 4 + 2 * 5 * 8 + (3 + 3 + 2 + 2) * 8 + 2 * 3 * 3 * 4;
  EXPECT_EQ(std::filesystem::file_size(path), 12 + settings + (4 + 16) + 8 + heads + 8);
  std::filesystem::remove(path);
}

TEST(Checkpoint, DamagedForeignOrNewerFilesAreRefusedByName) {
  const std::string path = temp_path("damaged.ckpt");
  const std::string good = mapping::encode_checkpoint(sample_checkpoint());

  write_bytes(path, good.substr(0, good.size() - 20));
  EXPECT_NE(error_of([&] { mapping::read_checkpoint(path); }).find(path + ": checksum mismatch"), std::string::npos);

  std::string flipped = good;
  flipped[good.size() / 2] ^= 1;
  write_bytes(path, flipped);
  EXPECT_NE(error_of([&] { mapping::read_checkpoint(path); }).find("damaged or truncated"), std::string::npos);

  write_bytes(path, "FTMAP\0\0\0 a map, not a checkpoint");
  EXPECT_NE(error_of([&] { mapping::read_checkpoint(path); }).find(path + ": not a focustune training checkpoint"),
            std::string::npos);

  std::string newer = good;
  const uint32_t version = mapping::kCheckpointVersion + 1;
  std::memcpy(&newer[8], &version, 4);
  write_bytes(path, with_checksum(newer));
  EXPECT_NE(error_of([&] { mapping::read_checkpoint(path); }).find("checkpoint version 2 is newer"), std::string::npos);

  // A checksum that matches bytes which contradict themselves: an array count beyond the file.
  std::string huge = good;
  const size_t count_at = good.size() - 8 - (3 * 4 + 8) * 3 - (2 * 8 + 8) * 2;  // the last head's loss count
  uint64_t n;
  std::memcpy(&n, &huge[count_at], 8);
  ASSERT_EQ(n, 2u) << "the offset arithmetic no longer finds the last head's loss count";
  n = uint64_t(1) << 40;
  std::memcpy(&huge[count_at], &n, 8);
  write_bytes(path, with_checksum(huge));
  EXPECT_NE(error_of([&] { mapping::read_checkpoint(path); }).find("a head's losses holds 1099511627776 values"),
            std::string::npos);

  std::filesystem::remove(path);
  EXPECT_NE(error_of([&] { mapping::read_checkpoint(path); }, ErrorCode::Io).find(path), std::string::npos);
}

TEST(Checkpoint, OtherSettingsAreNamed) {
  const std::map<std::string, std::string> saved = {{"batch", "5120"}, {"epochs", "16"}};
  mapping::check_same_settings("run.ckpt", saved, saved);
  const std::string e = error_of([&] { mapping::check_same_settings("run.ckpt", saved, {{"batch", "5120"}, {"epochs", "8"}}); },
                                 ErrorCode::InvalidArgument);
  EXPECT_NE(e.find("run.ckpt was written by a run with epochs = 16, this run has 8"), std::string::npos) << e;
  EXPECT_NE(error_of([&] { mapping::check_same_settings("run.ckpt", saved, {{"batch", "5120"}}); },
                     ErrorCode::InvalidArgument)
                .find("epochs = 16, this run has (not set)"),
            std::string::npos);
  EXPECT_NE(error_of([&] { mapping::check_same_settings("run.ckpt", {{"batch", "5120"}}, saved); },
                     ErrorCode::InvalidArgument)
                .find("epochs = (not set), this run has 16"),
            std::string::npos);
}

// The heads of a checkpoint must fit the training the resuming run would do.
TEST(Checkpoint, HeadsThatDoNotFitThisTrainingAreRefused) {
  const mapping::MapCheckpoint c = sample_checkpoint();  // 3 weights each; 3 and 2 iterations done
  mapping::check_resumed_heads("run.ckpt", c, 3, {3, 10});
  mapping::check_resumed_heads("run.ckpt", c, 3, {3, 2});  // the last head finished too
  EXPECT_NE(error_of([&] { mapping::check_resumed_heads("run.ckpt", c, 4, {3, 10}); })
                .find("run.ckpt: head 0 holds 3 weights, this run's head has 4; delete it to start over"),
            std::string::npos);
  EXPECT_NE(error_of([&] { mapping::check_resumed_heads("run.ckpt", c, 3, {3, 1}); })
                .find("head 1 has run 2 iterations, this run's training has 1"),
            std::string::npos);
  EXPECT_NE(error_of([&] { mapping::check_resumed_heads("run.ckpt", c, 3, {5, 10}); })
                .find("head 0 stopped after 3 of 5 iterations, yet a later head has started"),
            std::string::npos);
  EXPECT_NE(error_of([&] { mapping::check_resumed_heads("run.ckpt", c, 3, {3}); })
                .find("holds 2 heads for 1 clusters"),
            std::string::npos);
}

// --fit-buffer's capacity comes back from the settings, or 0 when they do not say it plainly.
TEST(Checkpoint, FittedBufferCapacityIsReadFromTheSettings) {
  mapping::MapCheckpoint c;
  EXPECT_EQ(mapping::checkpoint_buffer_capacity(c), 0u);
  c.settings["buffer_capacity"] = "760000";
  EXPECT_EQ(mapping::checkpoint_buffer_capacity(c), 760000u);
  c.settings["buffer_capacity"] = "760000x";
  EXPECT_EQ(mapping::checkpoint_buffer_capacity(c), 0u);
}

}  // namespace
}  // namespace focustune::test
