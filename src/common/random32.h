#pragma once
// The 32-bit counter-based generator that the sampling shaders use (shaders/include/random.glsl
// holds the same functions, operation for operation): GPUs may lack shaderInt64, so the GPU
// cannot run CounterRng (common/random.h). Every draw is a pure function of (seed, stream, index),
// so the CPU reference and the tests reproduce GPU draws bit-exactly, whatever the order of
// evaluation. All arithmetic is uint32_t, which wraps modulo 2^32 exactly as GLSL's uint does.
#include <cstdint>

namespace focustune {

// Chris Wellons' "lowbias32" integer mix (bijective on 32 bits, bias ~0.17 of a perfect mix).
inline uint32_t rng32_mix(uint32_t x) {
  x ^= x >> 16;
  x *= 0x21f0aaadu;
  x ^= x >> 15;
  x *= 0x735a2d97u;
  x ^= x >> 15;
  return x;
}

// The key of one stream (for sampling: one visit of one image) under a seed.
inline uint32_t rng32_key(uint32_t seed, uint32_t stream) {
  return rng32_mix(rng32_mix(seed + 0x9e3779b9u) ^ stream);
}

// Draw number `index` of the stream with this key. For a fixed key, a bijection of index.
inline uint32_t rng32_draw(uint32_t key, uint32_t index) { return rng32_mix(rng32_mix(index ^ key) + key); }

// Bits of the Feistel domain for [0, n): an even count, at least 2, with 2^bits >= n.
inline uint32_t rng32_permute_bits(uint32_t n) {
  uint32_t bits = 2;
  while (bits < 32 && ((n - 1u) >> bits) != 0) bits += 2;  // 2^bits < n
  return bits;
}

// Element i of a seeded random permutation of [0, n) (i < n): a four-round balanced Feistel
// network on `bits` bits (a bijection of [0, 2^bits)), walked until it lands inside [0, n)
// (cycle walking keeps it a bijection of [0, n)). 2^bits < 4n, so the expected walk is < 4 steps.
inline uint32_t rng32_permute(uint32_t key, uint32_t i, uint32_t n) {
  const uint32_t bits = rng32_permute_bits(n);
  const uint32_t half = bits / 2;
  const uint32_t mask = half >= 32 ? 0xffffffffu : (1u << half) - 1u;
  uint32_t x = i;
  do {
    uint32_t l = x >> half, r = x & mask;
    for (uint32_t round = 0; round < 4; ++round) {
      const uint32_t f = rng32_draw(key ^ (0x85ebca6bu * (round + 1u)), r) & mask;
      const uint32_t t = l ^ f;
      l = r;
      r = t;
    }
    x = (l << half) | r;
  } while (x >= n);
  return x;
}

}  // namespace focustune
