#pragma once
// The JSON text of every device profile in profiles/, embedded at build time
// (cmake/Profiles.cmake generates the definition), so a profile name works wherever the library
// runs.
#include <vector>

namespace focustune::gpu {

struct EmbeddedProfile {
  const char* name;  // the file's name without .json
  const char* json;
};

const std::vector<EmbeddedProfile>& embedded_profiles();  // generated

}  // namespace focustune::gpu
