#pragma once
// Seeded shuffles for mapping: the frame order of each fill pass and the instance order of each
// training epoch.
#include <cstdint>
#include <utility>
#include <vector>

#include "common/random.h"

namespace focustune::mapping {

// Streams of the run's seed, so the frame order, the epoch shuffles and the head initialisation
// never draw the same numbers.
constexpr uint64_t kFrameOrderStream = 0x6f72646572ull;  // "order"
constexpr uint64_t kShuffleStream = 0x73687566ull;       // "shuf"

// Fisher-Yates with counter-based draws: the permutation depends on (seed, stream, round) only.
inline std::vector<uint32_t> permutation(uint32_t n, uint64_t seed, uint64_t stream, uint64_t round) {
  std::vector<uint32_t> p(n);
  for (uint32_t i = 0; i < n; ++i) p[i] = i;
  CounterRng rng(seed, stream, round);
  for (uint32_t i = n; i > 1; --i) std::swap(p[i - 1], p[rng.next() % i]);
  return p;
}

}  // namespace focustune::mapping
