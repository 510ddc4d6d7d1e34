// Every input the fuzzers (tests/fuzz, tools/fuzz.sh) found crashing, hanging or exhausting
// memory, fed to its reader the way the fuzz target feeds it: each must now be refused with a
// focustune::Error whose message says what is wrong; beside them, inputs written by hand for
// faults found reading the readers while the fuzzers ran (each crashed the unfixed fuzz target).
// The inputs live in tests/fuzz/regressions/<target>/; each has an entry in kCases with a phrase
// its message must hold.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "common/error.h"
#include "fuzz/checksum_fixup.h"
#include "fuzz/fuzz_colmap.h"
#include "fuzz/fuzz_input.h"
#include "fuzz/fuzz_torch_input.h"
#include "io/colmap_model.h"
#include "io/nvm_model.h"
#include "io/onnx_model.h"
#include "io/pose_file.h"
#include "io/torch_state_dict.h"
#include "map/map_file.h"
#include "mapping/checkpoint.h"
#include "test_files.h"

namespace focustune {
namespace {

namespace fs = std::filesystem;

struct Case {
  const char* target;  // the fuzz target, and the folder under tests/fuzz/regressions
  const char* file;
  const char* message;  // a phrase the error message must contain
};

const Case kCases[] = {
    // Found by fuzz_torch: a mutated central directory claims a ~2 GB record; the reader allocated
    // (and zeroed) what the directory said before reading a byte: seconds and gigabytes per file.
    {"fuzz_torch", "zip-record-claims-2gb", "is corrupt"},
    // By hand: a FloatStorage of 2^62 elements in an empty record. 2^62 * 4 bytes wraps around to
    // 0, so the size check passed.
    {"fuzz_torch", "storage-size-wraps", "holds 0 bytes, its 4611686018427387904 float32 elements need"},
    // By hand: a camera count of 1e17; the reader reserved that many images up front
    // (std::length_error, not a focustune::Error).
    {"fuzz_nvm", "camera-count-1e17", "the file ends before camera 2 of 99999999999999999"},
    // By hand: a head configuration 65536 wide in a small file; each layer's weights (16 GB) were
    // allocated before checking that the section holds them.
    {"fuzz_map", "head-65536-wide", "truncated while reading the weights of layer"},
    // By hand: an initialiser of shape [2^62] with empty raw_data. 2^62 * 4 bytes wraps around to 0,
    // so the size check passed and the reader asked for 2^62 floats (std::length_error).
    {"fuzz_onnx", "raw-size-wraps", "raw_data holds 0 bytes"},
    // Found by fuzz_torch (LeakSanitizer, 2026-12-14): a pickle that memoises a dict and SETITEMs
    // it into itself; the shared_ptr cycle was never freed. Refused as before, and now freed:
    // tools/sanitize.sh replays this with LeakSanitizer on.
    {"fuzz_torch", "dict-contains-itself", "opcode 0xff is not supported in a state_dict"},
    // Found by fuzz_checkpoint (2026-12-15): three settings all named "" decoded into one, so the
    // checkpoint did not encode back to its bytes; repeated or unsorted names are refused now.
    {"fuzz_checkpoint", "settings-repeated", "setting '' is repeated or out of order"},
    // Found by fuzz_map in CI (2026-12-24): a views section of 111 bytes claiming 2^27 clusters'
    // views; the reader sized the list (4 GiB) from the count before reading one of them.
    {"fuzz_map", "views-count-4e9", "the section is too short for 134217728 clusters' views"},
    // Found by fuzz_onnx without ../shared's seeds (2026-12-24): an INT64 tensor whose shape says
    // 2^30 values and that holds none; the reader reserved them (8 GiB) before comparing.
    {"fuzz_onnx", "int64-shape-2pow30", "raw_data holds 0 bytes, shape [1073741824] needs 1073741824 values"},
};

fs::path regressions_dir() { return fs::path(FOCUSTUNE_SOURCE_DIR) / "tests/fuzz/regressions"; }

// Runs the reader of `target` on `bytes` as the fuzz target does. Returns the path or name its
// messages should mention.
std::string run_reader(const std::string& target, const std::string& bytes, const std::string& name) {
  const auto* data = reinterpret_cast<const uint8_t*>(bytes.data());
  if (target == "fuzz_map") {
    map::decode_map(fuzz::with_checksum(data, bytes.size()), name);
    return name;
  }
  if (target == "fuzz_checkpoint") {
    mapping::decode_checkpoint(fuzz::with_checksum(data, bytes.size()), name);
    return name;
  }
  if (target == "fuzz_onnx") {
    io::extract_xfeat_weights(io::parse_onnx_model(data, bytes.size(), name));
    return name;
  }
  if (target == "fuzz_colmap_text" || target == "fuzz_colmap_binary") {
    const bool text = target == "fuzz_colmap_text";
    const std::string dir = fuzz::colmap_input_to_dir(data, bytes.size(), text ? ".txt" : ".bin");
    io::read_colmap_model(dir, text ? io::ColmapFormat::Text : io::ColmapFormat::Binary);
    return dir;
  }
  if (target == "fuzz_torch") {
    const std::string path = fuzz::torch_input_to_file(data, bytes.size());
    io::read_torch_state_dict(path);
    return path;
  }
  const std::string path = fuzz::write_scratch(target == "fuzz_nvm" ? "model.nvm" : "poses.txt", bytes);
  if (target == "fuzz_nvm") io::read_nvm(path);
  else if (target == "fuzz_pose") io::read_pose_file_ace(path);
  else ADD_FAILURE() << "unknown fuzz target " << target;
  return path;
}

TEST(FuzzRegressions, EveryInputIsRefusedWithAClearError) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(std::string(c.target) + "/" + c.file);
    const fs::path file = regressions_dir() / c.target / c.file;
    ASSERT_TRUE(fs::is_regular_file(file)) << file;
    const std::string bytes = test::read_bytes(file.string());
    std::string named;
    try {
      named = run_reader(c.target, bytes, file.string());
      ADD_FAILURE() << "the reader accepted it";
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::Format) << e.what();
      const std::string msg = e.what();
      EXPECT_NE(msg.find(c.message), std::string::npos) << msg;
      // Every reader names the file it refused (the scratch copy, or the name given for bytes).
      const bool names_file = msg.find(fuzz::scratch_dir()) != std::string::npos || msg.find(file.string()) != std::string::npos;
      EXPECT_TRUE(names_file) << msg;
    }
  }
  fs::remove_all(fuzz::scratch_dir());
}

// A regression input without an expectation would never run: every file must be listed.
TEST(FuzzRegressions, EveryStoredInputHasACase) {
  std::set<std::string> listed;
  for (const Case& c : kCases) listed.insert(std::string(c.target) + "/" + c.file);
  size_t files = 0;
  for (const auto& target : fs::directory_iterator(regressions_dir()))
    for (const auto& f : fs::directory_iterator(target.path())) {
      ++files;
      const std::string key = target.path().filename().string() + "/" + f.path().filename().string();
      EXPECT_TRUE(listed.count(key)) << key << " has no entry in kCases";
    }
  EXPECT_EQ(files, listed.size());
}

}  // namespace
}  // namespace focustune
