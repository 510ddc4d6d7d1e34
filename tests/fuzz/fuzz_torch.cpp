// read_torch_state_dict: torch.save'd .pt archives, raw or with a fuzzed data.pkl in a valid
// archive (fuzz_torch_input.h).
#include <cstddef>
#include <cstdint>

#include "common/error.h"
#include "fuzz_torch_input.h"
#include "io/torch_state_dict.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = focustune::fuzz::torch_input_to_file(data, size);
  if (path.empty()) return 0;
  try {
    const focustune::io::StateDict d = focustune::io::read_torch_state_dict(path);
    for (const focustune::storage::TensorFile& t : d.tensors)
      if (t.dtype != focustune::storage::StoredType::Other && size_t(t.numel()) != t.data.size()) __builtin_trap();
  } catch (const focustune::Error&) {
  }
  return 0;
}
