// Driver quirks (gpu/driver_quirks.h) by hand: which devices, drivers and host architectures each
// one matches, and what it leaves alone.
#include <gtest/gtest.h>

#include "gpu/driver_quirks.h"

namespace focustune::test {
namespace {

gpu::DeviceInfo lavapipe(const std::string& llvm) {
  gpu::DeviceInfo d;
  d.name = "llvmpipe (LLVM " + llvm + ", 128 bits)";
  d.driver_name = "llvmpipe";
  d.driver_info = "Mesa 22.3.6 (LLVM " + llvm + ")";
  d.storage_16bit = true;
  return d;
}

TEST(DriverQuirks, Fp16StorageOffForLlvm15LavapipeOnAarch64Only) {
  gpu::DeviceInfo d = lavapipe("15.0.6");
  gpu::apply_driver_quirks(d, "aarch64");
  EXPECT_FALSE(d.storage_16bit);
  ASSERT_EQ(d.driver_quirks.size(), 1u);
  EXPECT_NE(d.driver_quirks[0].find("LLVM 15 on aarch64"), std::string::npos) << d.driver_quirks[0];

  for (const auto& [llvm, arch] : {std::pair{"15.0.6", "x86_64"}, std::pair{"16.0.0", "aarch64"}}) {
    gpu::DeviceInfo other = lavapipe(llvm);
    gpu::apply_driver_quirks(other, arch);
    EXPECT_TRUE(other.storage_16bit) << llvm << " " << arch;
    EXPECT_TRUE(other.driver_quirks.empty());
  }
  gpu::DeviceInfo mali;
  mali.name = "Mali-G710";
  mali.driver_name = "Mali";
  mali.storage_16bit = true;
  gpu::apply_driver_quirks(mali, "aarch64");
  EXPECT_TRUE(mali.storage_16bit);
  EXPECT_TRUE(mali.driver_quirks.empty());
}

TEST(DriverQuirks, HostArchitectureIsThisBuilds) {
#if defined(__x86_64__)
  EXPECT_EQ(gpu::host_architecture(), "x86_64");
#elif defined(__aarch64__)
  EXPECT_EQ(gpu::host_architecture(), "aarch64");
#endif
}

}  // namespace
}  // namespace focustune::test
