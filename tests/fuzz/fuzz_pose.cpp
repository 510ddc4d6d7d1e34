// read_pose_file_ace: the pose files `focustune eval` writes and reads back.
#include <cstddef>
#include <cstdint>

#include "common/error.h"
#include "fuzz_input.h"
#include "io/pose_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = focustune::fuzz::write_scratch("poses.txt", data, size);
  try {
    for (const focustune::io::PoseRecord& r : focustune::io::read_pose_file_ace(path))
      if (!r.camera_to_world.allFinite()) __builtin_trap();
  } catch (const focustune::Error&) {
  }
  return 0;
}
