// decode_checkpoint: the training checkpoint `map --checkpoint` resumes from, straight from bytes,
// with the right checksum put in first (checksum_fixup.h), as fuzz_map does. A decoded checkpoint
// must encode to the same bytes: the format has one encoding of each checkpoint.
#include <cstddef>
#include <cstdint>
#include <string>

#include "checksum_fixup.h"
#include "common/error.h"
#include "mapping/checkpoint.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const std::string bytes = focustune::fuzz::with_checksum(data, size);
    const focustune::mapping::MapCheckpoint c = focustune::mapping::decode_checkpoint(bytes, "fuzz.ckpt");
    if (focustune::mapping::encode_checkpoint(c) != bytes) __builtin_trap();
  } catch (const focustune::Error&) {
  }
  return 0;
}
