#pragma once
// Where tests find ../shared (datasets, weights, reference outputs): $FOCUSTUNE_SHARED, else the
// folder beside the source tree. CI has it; elsewhere tests that need it skip loudly.
#include <cstdlib>
#include <fstream>
#include <string>

namespace focustune::test {

inline std::string shared_root() {
  const char* env = std::getenv("FOCUSTUNE_SHARED");
  return env && *env ? std::string(env) : std::string(FOCUSTUNE_TEST_SHARED);
}

// The full path of a file under shared/, or "" when it is not there.
inline std::string shared_path(const std::string& relative) {
  const std::string p = shared_root() + "/" + relative;
  return std::ifstream(p).good() ? p : std::string();
}

}  // namespace focustune::test
