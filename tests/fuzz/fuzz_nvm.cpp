// read_nvm: VisualSfM NVM_V3 files (Cambridge Landmarks, Aachen).
#include <cstddef>
#include <cstdint>

#include "common/error.h"
#include "fuzz_input.h"
#include "io/nvm_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = focustune::fuzz::write_scratch("model.nvm", data, size);
  try {
    for (const focustune::scene::SfmModel& m : focustune::io::read_nvm(path))
      for (const focustune::scene::SfmImage& im : m.images) {
        if (im.camera < 0 || size_t(im.camera) >= m.cameras.size()) __builtin_trap();
        for (uint32_t p : im.observed_points)
          if (p >= m.points.size()) __builtin_trap();
      }
  } catch (const focustune::Error&) {
  }
  return 0;
}
