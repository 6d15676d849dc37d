// Deterministic pseudo-random numbers owned by each scene and agent.
//
// xoshiro256++ (Blackman & Vigna) seeded through splitmix64 from (seed, stream), so
// (seed, env index) pairs give independent, reproducible streams. Normal samples come from
// the project's own polar sampler rather than std::normal_distribution, whose output differs
// between standard libraries: a seed gives the same numbers on every platform.
#pragma once

#include <cmath>
#include <cstdint>

namespace splkeeper::sim {

class Rng {
 public:
  Rng() { seed(0, 0); }
  Rng(std::uint64_t seed_value, std::uint64_t stream) { seed(seed_value, stream); }

  // Re-seeds from a user seed and a stream index (e.g. the env index in a batch).
  void seed(std::uint64_t seed_value, std::uint64_t stream) {
    std::uint64_t sm = seed_value ^ (0x9E3779B97F4A7C15ULL * (stream + 1));
    for (auto& word : state_) word = splitmix64(sm);
    has_spare_normal_ = false;
  }

  // Uniform 64-bit integer.
  std::uint64_t next_u64() {
    const std::uint64_t result = rotl(state_[0] + state_[3], 23) + state_[0];
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = rotl(state_[3], 45);
    return result;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

  // Uniform in [low, high).
  double uniform(double low, double high) { return low + (high - low) * uniform(); }

  // Uniform integer in [0, n); n > 0. Lemire's multiply-shift, bias below 2^-32 for small n.
  std::uint32_t uniform_int(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next_u64() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }

  // Standard normal sample (Marsaglia polar method; the second sample is cached).
  double normal() {
    if (has_spare_normal_) {
      has_spare_normal_ = false;
      return spare_normal_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    spare_normal_ = v * factor;
    has_spare_normal_ = true;
    return u * factor;
  }

  // Normal sample with the given mean and standard deviation.
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  std::uint64_t state_[4];
  double spare_normal_ = 0.0;
  bool has_spare_normal_ = false;
};

}  // namespace splkeeper::sim
