#include "common/version.h"

#include <string>

namespace focustune {

extern const char* const kGitRevision;  // generated at build time

const char* version_string() {
  static const std::string version = std::string(FOCUSTUNE_VERSION) + " (" + kGitRevision + ")";
  return version.c_str();
}

}  // namespace focustune
