#pragma once
// Random streams for the stochastic backends: xoshiro256++ (fast, 256-bit state, passes BigCrush)
// seeded through SplitMix64, so that a seed and a key (agent, instant) give an independent,
// reproducible stream on every platform — unlike std::uniform_real_distribution, whose output
// is implementation-defined.
#include <cstdint>

namespace etdmpc::solvers {

/// SplitMix64 step: a good mixer for turning seeds and keys into state.
constexpr std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// One seed from a seed and up to two keys, e.g. stream_seed(seed, agent, instant).
constexpr std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t key1 = 0,
                                    std::uint64_t key2 = 0) {
  std::uint64_t s = seed;
  std::uint64_t h = splitmix64(s);
  s = h ^ (key1 * 0xD1B54A32D192ED03ULL);
  h = splitmix64(s);
  s = h ^ (key2 * 0x8CB92BA72F3D8DD7ULL);
  return splitmix64(s);
}

class Xoshiro256pp {
 public:
  explicit constexpr Xoshiro256pp(std::uint64_t seed) {
    for (auto& word : s_) word = splitmix64(seed);
  }

  constexpr std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1): the top 53 bits as a double.
  constexpr double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  constexpr double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

 private:
  static constexpr std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4]{};
};

}  // namespace etdmpc::solvers
