#pragma once
// Counter-based random numbers (SplitMix64 over a hashed key): the value for (seed, a, b, c, n)
// does not depend on what was drawn before, so results stay the same whatever the processing
// order or thread count. shaders/include/random.glsl implements the same generator on the GPU.
#include <cstdint>

namespace focustune {

inline uint64_t splitmix64(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

class CounterRng {
 public:
  CounterRng(uint64_t seed, uint64_t a = 0, uint64_t b = 0, uint64_t c = 0)
      : key_(splitmix64(splitmix64(splitmix64(splitmix64(seed) ^ a) ^ b) ^ c)) {}
  uint64_t next() { return splitmix64(key_ ^ splitmix64(counter_++)); }
  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return double(next() >> 11) * (1.0 / 9007199254740992.0); }

 private:
  uint64_t key_;
  uint64_t counter_ = 0;
};

}  // namespace focustune
