// Deterministic pseudo-random numbers owned by each scene and agent.
//
// xoshiro256++ (Blackman & Vigna) seeded through splitmix64 from (seed, stream), so
// (seed, env index) pairs give independent, reproducible streams. Normal samples come from
// the project's own ziggurat sampler rather than std::normal_distribution, whose output differs
// between standard libraries: a seed gives the same numbers with every standard library.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "splkeeper/sim/lanes.hpp"

namespace splkeeper::sim {

// Who draws from a stream. Scenes and agents seeded with the same (seed, stream) still get
// unrelated numbers, so exploration never echoes the scene's noise.
enum class RngDomain : std::uint64_t { kScene = 0, kAgent = 1 };

class Rng {
 public:
  // The generator's four state words, for lanes that step many streams at once (RngLanes).
  struct State {
    std::uint64_t words[4];
  };

  Rng() { seed(0, 0); }
  Rng(std::uint64_t seed_value, std::uint64_t stream, RngDomain domain = RngDomain::kScene) {
    seed(seed_value, stream, domain);
  }
  explicit Rng(const State& s) : state_(s) {}

  // Re-seeds from a user seed and a stream index (e.g. the env index in a batch).
  void seed(std::uint64_t seed_value, std::uint64_t stream, RngDomain domain = RngDomain::kScene) {
    std::uint64_t sm = seed_value ^ (0x9E3779B97F4A7C15ULL * (stream + 1)) ^
                       (0xD1B54A32D192ED03ULL * static_cast<std::uint64_t>(domain));
    for (auto& word : state_.words) word = splitmix64(sm);
  }

  // Uniform 64-bit integer.
  std::uint64_t next_u64() { return xoshiro_next(state_.words[0], state_.words[1], state_.words[2], state_.words[3]); }

  // One step of xoshiro256++ on its four state words; returns the output. `RngLanes` runs it
  // over many streams at once.
  SPLKEEPER_LANE_INLINE static std::uint64_t xoshiro_next(std::uint64_t& s0, std::uint64_t& s1, std::uint64_t& s2,
                                                          std::uint64_t& s3) {
    const std::uint64_t result = rotl(s0 + s3, 23) + s0;
    const std::uint64_t t = s1 << 17;
    s2 ^= s0;
    s3 ^= s1;
    s1 ^= s2;
    s0 ^= s3;
    s2 ^= t;
    s3 = rotl(s3, 45);
    return result;
  }

  // Uniform in [0, 1) with the top 53 bits of a draw. The integer is split in two exact halves,
  // each turned into a double through its bit pattern: the same value as a plain conversion, in
  // operations that SIMD lanes have on every x86-64 instruction set.
  SPLKEEPER_LANE_INLINE static double unit_of(std::uint64_t bits) {
    const std::uint64_t top = bits >> 11;  // 53 bits
    const double high = exact_double(top >> 26), low = exact_double(top & ((1ULL << 26) - 1));
    return (high * 0x1.0p26 + low) * 0x1.0p-53;
  }

  // Uniform in [0, 1) with 53 random bits.
  double uniform() { return unit_of(next_u64()); }

  // Uniform in [low, high).
  double uniform(double low, double high) { return low + (high - low) * uniform(); }

  // Uniform integer in [0, n); n > 0. Lemire's multiply-shift, bias below 2^-32 for small n.
  std::uint32_t uniform_int(std::uint32_t n) {
    return static_cast<std::uint32_t>(((next_u64() >> 32) * static_cast<std::uint64_t>(n)) >> 32);
  }

  // Standard normal sample: Marsaglia & Tsang's ziggurat with 128 layers in Doornik's form
  // (ZIGNOR); about 99 % of samples cost one 64-bit draw and a multiply.
  double normal() {
    const std::uint64_t bits = next_u64();
    double x;
    return ziggurat_rectangle(bits, x) ? x : normal_after_miss(bits);
  }

  // The common case of a normal draw from 64 bits: whether they fall in a layer's rectangle,
  // and the sample x if they do. Branch-free, so that `RngLanes` runs it over many streams.
  static bool ziggurat_rectangle(std::uint64_t bits, double& x) {
    const ZigguratTables& z = ziggurat_tables();
    return ziggurat_rectangle(z.x, z.ratio, bits, x);
  }
  SPLKEEPER_LANE_INLINE static bool ziggurat_rectangle(const double* layer_x, const double* layer_ratio,
                                                       std::uint64_t bits, double& x) {
    const double u = 2.0 * unit_of(bits) - 1.0;
    const std::uint64_t i = bits & 127u;
    x = u * layer_x[i];
    return std::abs(u) < layer_ratio[i];
  }

  // The rest of a normal draw whose first 64 bits missed the rectangles: the tail or a layer's
  // wedge, then new draws until one is accepted.
  double normal_after_miss(std::uint64_t bits) {
    const ZigguratTables& z = ziggurat_tables();
    for (;;) {
      const double u = 2.0 * unit_of(bits) - 1.0;
      const int i = static_cast<int>(bits & 127u);
      if (i == 0) {
        // Tail beyond R (Marsaglia's exponential rejection).
        double a, b;
        do {
          a = -std::log(1.0 - uniform()) / ZigguratTables::kR;
          b = -std::log(1.0 - uniform());
        } while (b + b < a * a);
        return u < 0.0 ? -(ZigguratTables::kR + a) : ZigguratTables::kR + a;
      }
      const double x = u * z.x[i];
      const double f0 = std::exp(-0.5 * (z.x[i] * z.x[i] - x * x));
      const double f1 = std::exp(-0.5 * (z.x[i + 1] * z.x[i + 1] - x * x));
      if (f1 + uniform() * (f0 - f1) < 1.0) return x;
      bits = next_u64();
      double y;
      if (ziggurat_rectangle(bits, y)) return y;
    }
  }

  // Normal sample with the given mean and standard deviation.
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

  State state() const { return state_; }
  void set_state(const State& s) { state_ = s; }

  // Layer edges of the ziggurat, computed once.
  struct ZigguratTables {
    static constexpr double kR = 3.442619855899;         // start of the tail
    static constexpr double kV = 9.91256303526217e-3;    // area of each layer
    double x[129];
    double ratio[128];
    ZigguratTables() {
      const double f = std::exp(-0.5 * kR * kR);
      x[0] = kV / f;
      x[1] = kR;
      for (int i = 2; i < 128; ++i) x[i] = std::sqrt(-2.0 * std::log(kV / x[i - 1] + std::exp(-0.5 * x[i - 1] * x[i - 1])));
      x[128] = 0.0;
      for (int i = 0; i < 128; ++i) ratio[i] = x[i + 1] / x[i];
    }
  };
  static const ZigguratTables& ziggurat_tables() {
    static const ZigguratTables tables;
    return tables;
  }
 private:
  SPLKEEPER_LANE_INLINE static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  // An integer below 2^52 as a double, exactly: its bits under the exponent of 2^52, minus 2^52.
  SPLKEEPER_LANE_INLINE static double exact_double(std::uint64_t v) {
    const std::uint64_t pattern = v | 0x4330000000000000ULL;
    double d;
    std::memcpy(&d, &pattern, sizeof d);
    return d - 0x1.0p52;
  }

  static std::uint64_t splitmix64(std::uint64_t& x) {
    std::uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  State state_;
};

}  // namespace splkeeper::sim
