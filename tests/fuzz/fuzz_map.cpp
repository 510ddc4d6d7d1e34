// decode_map: the map file `localize` and `eval` read, straight from bytes. The input's last 8
// bytes are replaced by the right checksum first (checksum_fixup.h): a 64-bit hash is a wall no mutation
// gets through, and what lies behind it (sections, head configuration, weights) is what to test.
#include <cstddef>
#include <cstdint>
#include <string>

#include "common/error.h"
#include "map/map_file.h"
#include "checksum_fixup.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const std::string bytes = focustune::fuzz::with_checksum(data, size);
    const focustune::map::Map m = focustune::map::decode_map(bytes, "fuzz.map");
    // What a reader of the map touches next: the clusters' parameters; and a decoded map must
    // encode again (or be refused as an Error) and decode to as many clusters.
    for (const auto& c : m.clusters) (void)c.parameter_count();
    const std::string again = focustune::map::encode_map(m);
    if (focustune::map::decode_map(again, "fuzz-again.map").clusters.size() != m.clusters.size()) __builtin_trap();
  } catch (const focustune::Error&) {
  }
  return 0;
}
