// parse_onnx_model (from bytes) and the XFeat architecture check that follows it on load.
#include <cstddef>
#include <cstdint>

#include "common/error.h"
#include "io/onnx_model.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const focustune::io::OnnxModel m = focustune::io::parse_onnx_model(data, size, "fuzz.onnx");
    const focustune::weights::XFeatWeights w = focustune::io::extract_xfeat_weights(m);
    (void)w.parameter_count();
  } catch (const focustune::Error&) {
  }
  return 0;
}
