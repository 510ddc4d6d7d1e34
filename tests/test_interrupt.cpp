// An interrupted `focustune map` (SIGINT, as Ctrl-C sends it) stops within seconds, exits 130
// with a message, and leaves nothing at the output path (issue 8).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "cli_runner.h"
#include "shared_data.h"

namespace focustune::test {
namespace {

namespace fs = std::filesystem;

TEST(Interrupt, SigintStopsMapQuicklyAndWritesNothing) {
  const std::string scene = shared_root() + "/data/7scenes_redkitchen";
  if (shared_path("data/7scenes_redkitchen/sfm/images.bin").empty() || shared_path("weights/xfeat/xfeat.onnx").empty())
    GTEST_SKIP() << "SHARED DATA MISSING: data/7scenes_redkitchen or weights/xfeat under " << shared_root();
  const fs::path dir = fs::temp_directory_path() / ("focustune_interrupt_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string map = (dir / "never.map").string();
  // A budget that runs for minutes; the signal comes after 12 s, in the fill or the training (after
  // the first visit, whose submit compiles the pipelines on a cold shader cache).
  const std::string cmd = std::string(FOCUSTUNE_CLI_PATH) + " --shared " + shared_root() + " map " + scene +
                          "/train " + map + " --sfm " + scene + "/sfm --height 240 --buffer 400000 --head-width 128";
  const CliRun r = run_shell("( " + cmd + " & pid=$!; sleep 12; t0=$(date +%s.%N); kill -INT $pid; wait $pid; rc=$?; "
                             "t1=$(date +%s.%N); echo \"rc=$rc stop_seconds=$(awk \"BEGIN { print $t1 - $t0 }\")\" )");
  std::printf("%s\n", r.output.substr(r.output.size() > 600 ? r.output.size() - 600 : 0).c_str());
  EXPECT_NE(r.output.find("rc=130"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("interrupted"), std::string::npos) << r.output;
  const size_t at = r.output.find("stop_seconds=");
  ASSERT_NE(at, std::string::npos) << r.output;
  EXPECT_LT(std::stod(r.output.substr(at + 13)), 5.0) << r.output;
  EXPECT_FALSE(fs::exists(map));
  // No temporary file left behind either.
  for (const auto& e : fs::directory_iterator(dir)) ADD_FAILURE() << "left behind: " << e.path();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace focustune::test
