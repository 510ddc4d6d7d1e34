// The focustune command as a user runs it: exit codes and messages.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <string>
#include <sys/wait.h>

#include "cli_runner.h"

namespace focustune::test {

TEST(Cli, DevicesListsLimitsAndTheChosenDevice) {
  const CliRun r = run_cli("devices");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("shared memory"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("storage buffer"), std::string::npos);
  EXPECT_NE(r.output.find("subgroup size"), std::string::npos);
  EXPECT_NE(r.output.find("fp16"), std::string::npos);
  EXPECT_NE(r.output.find("focustune uses ["), std::string::npos);
}

TEST(Cli, NoVulkanDriverIsAClearErrorAndNonZeroExit) {
  // Point the loader at a driver manifest that does not exist: as on a machine without a GPU driver.
  const CliRun r = run_cli("devices", "VK_ICD_FILENAMES=/nonexistent/icd.json VK_DRIVER_FILES=/nonexistent/icd.json");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("no Vulkan"), std::string::npos) << r.output;
}

TEST(Cli, UnknownDeviceNamesTheAvailableOnes) {
  const CliRun r = run_cli("--device no-such-gpu devices");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_NE(r.output.find("available devices"), std::string::npos) << r.output;
}

TEST(Cli, SelfcheckPassesEveryKernel) {
  const CliRun r = run_cli("--validation selfcheck");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find(" 0 failed"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("FAIL"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("[vulkan"), std::string::npos) << "validation message: " << r.output;
}

TEST(Cli, ProfilePrintsPerKernelTimes) {
  const CliRun r = run_cli("--profile selfcheck");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("GPU time per kernel"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("add_f32"), std::string::npos) << r.output;
}

TEST(Cli, VersionAndUsageErrors) {
  const CliRun v = run_cli("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_NE(v.output.find("focustune 0."), std::string::npos) << v.output;
  // The revision is the source tree's commit at the last build, not at the last configure.
  const CliRun head = run_shell("git -C " + std::string(FOCUSTUNE_SOURCE_DIR) + " rev-parse --short HEAD");
  if (head.code == 0 && head.output.size() > 1) {
    EXPECT_NE(v.output.find(head.output.substr(0, head.output.size() - 1)), std::string::npos)
        << v.output << " does not name the commit " << head.output;
  }
  EXPECT_EQ(run_cli("").code, 2);
  EXPECT_EQ(run_cli("devices --no-such-flag").code, 2);
}

}  // namespace focustune::test
