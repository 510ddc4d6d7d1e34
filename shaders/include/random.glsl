// The 32-bit counter-based generator of the sampling kernels; src/common/random32.h holds the
// same functions, operation for operation, so the CPU reference reproduces every GPU draw
// bit-exactly. 32-bit only: GPUs may lack shaderInt64. See random32.h for the reasoning.

// Chris Wellons' "lowbias32" integer mix.
uint rng32_mix(uint x) {
  x ^= x >> 16;
  x *= 0x21f0aaadu;
  x ^= x >> 15;
  x *= 0x735a2d97u;
  x ^= x >> 15;
  return x;
}

uint rng32_key(uint seed, uint stream) { return rng32_mix(rng32_mix(seed + 0x9e3779b9u) ^ stream); }

uint rng32_draw(uint key, uint index) { return rng32_mix(rng32_mix(index ^ key) + key); }

uint rng32_permute_bits(uint n) {
  uint bits = 2u;
  // (1 << bits) < n, written so that bits = 32 needs no 64-bit shift.
  while (bits < 32u && ((n - 1u) >> bits) != 0u) bits += 2u;
  return bits;
}

// Element i of a seeded random permutation of [0, n): a four-round Feistel network with cycle walking.
uint rng32_permute(uint key, uint i, uint n) {
  const uint bits = rng32_permute_bits(n);
  const uint half_bits = bits / 2u;
  const uint mask = half_bits >= 32u ? 0xffffffffu : (1u << half_bits) - 1u;
  uint x = i;
  do {
    uint l = x >> half_bits, r = x & mask;
    for (uint round = 0u; round < 4u; ++round) {
      const uint f = rng32_draw(key ^ (0x85ebca6bu * (round + 1u)), r) & mask;
      const uint t = l ^ f;
      l = r;
      r = t;
    }
    x = (l << half_bits) | r;
  } while (x >= n);
  return x;
}
