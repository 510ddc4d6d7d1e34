// read_colmap_model on cameras.bin / images.bin / points3D.bin.
#include "fuzz_colmap_check.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return focustune::fuzz::fuzz_colmap(data, size, focustune::io::ColmapFormat::Binary, ".bin");
}
