#pragma once
// The whole-scene ci-budget map's recorded hash (tests/recorded/ci_map.sha256), for the tests that
// make that map (`focustune map`, the C API's ft_mapper) and must get it bit for bit.
#include <cstdio>
#include <fstream>
#include <map>
#include <string>

#include "cli_runner.h"
#include "gpu_test.h"
#include "map/map_file.h"

namespace focustune::test {

// tools/bench_redkitchen.sh's ci budget, as `focustune map` flags.
inline const char* const kCiBudgetMapFlags =
    "--height 240 --radius 2.5 --buffer 200000 --samples-per-image 1024 --batch 1024 --epochs 5 --head-width 128";

// What a map's bits depend on besides its inputs and settings: the Vulkan device and driver (and
// the device profile it is presented as, which picks kernels and the feature type), the CPU
// (lavapipe's LLVM compiles every kernel for the host CPU it runs on), and the compiler and flags
// of this build (host arithmetic, e.g. FMA contraction, feeds the GPU's inputs).
inline std::string arithmetic_fingerprint() {
  const gpu::DeviceInfo& d = shared_context().info();
  std::map<std::string, std::string> cpu;
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line) && !line.empty();) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(key.find_last_not_of(" \t") + 1);
    cpu.emplace(key, colon + 2 <= line.size() ? line.substr(colon + 2) : "");
  }
  return d.display_name() + " | " + d.driver_info + " | " + cpu["model name"] + " family " + cpu["cpu family"] +
         " model " + cpu["model"] + " stepping " + cpu["stepping"] + " | " + FOCUSTUNE_BUILD_FINGERPRINT;
}

// tests/recorded/ci_map.sha256: "SHA256  FINGERPRINT" lines; the hash recorded for this
// fingerprint, or empty.
inline std::string recorded_ci_map_hash(const std::string& fingerprint) {
  std::ifstream in(std::string(FOCUSTUNE_SOURCE_DIR) + "/tests/recorded/ci_map.sha256");
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != '#' && line.size() > 66 && line.substr(66) == fingerprint) return line.substr(0, 64);
  return "";
}

// The SHA-256 of the map at `path` less its embedded backbone and its mapping views (the record
// predates those sections, which hold no trained weight), written beside it as `scratch`.
inline std::string heads_only_sha256(const std::string& path, const std::string& scratch) {
  map::Map m = map::read_map(path);
  m.embedded_backbone.reset();
  m.views.clear();
  map::write_map(scratch, m);
  const CliRun sha = run_shell("sha256sum " + scratch);
  return sha.code == 0 ? sha.output.substr(0, 64) : "sha256sum failed: " + sha.output;
}

// Checks the map at `path` against the record for this machine; with none recorded, prints the
// hash loudly (FOCUSTUNE_REQUIRE_MAP_HASH=1 makes that a failure, for a machine that must hold it).
inline void expect_recorded_ci_map(const std::string& path, const std::string& scratch) {
  const std::string hash = heads_only_sha256(path, scratch);
  const std::string fingerprint = arithmetic_fingerprint(), recorded = recorded_ci_map_hash(fingerprint);
  if (recorded.empty()) {
    const char* require = std::getenv("FOCUSTUNE_REQUIRE_MAP_HASH");
    if (require && std::string(require) == "1") ADD_FAILURE() << "no recorded ci map hash for " << fingerprint;
    std::printf("NO RECORDED CI MAP HASH for '%s' (tests/recorded/ci_map.sha256): this build's map is %s\n",
                fingerprint.c_str(), hash.c_str());
  } else {
    EXPECT_EQ(hash, recorded) << "the ci-budget map changed on " << fingerprint;
  }
}

}  // namespace focustune::test
