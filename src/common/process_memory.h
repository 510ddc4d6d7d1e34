#pragma once
// The host memory this process has used: for the memory figures of `map --json` and `eval
// --json` beside the device's (on unified-memory devices such as phones and lavapipe, device
// memory is host memory and counts in both).
#include <cstdint>

namespace focustune {

// The peak resident set size of this process so far, in bytes (getrusage's ru_maxrss); 0 where
// the platform does not say.
uint64_t peak_host_bytes();

}  // namespace focustune
