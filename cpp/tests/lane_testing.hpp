// What the lane tests share: the instruction sets they run on (the baseline and each SIMD build
// this CPU runs; on a CPU without AVX-512, asking for it would only run the AVX2 build again),
// seeded sets of tasks, and equality bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <ostream>
#include <string>
#include <vector>

#include "splkeeper/sim/lanes.hpp"

namespace splkeeper_tests {

inline std::vector<splkeeper::sim::LaneIsa> lane_isas() {
  using splkeeper::sim::LaneIsa;
  std::vector<LaneIsa> isas;
  for (LaneIsa isa : {LaneIsa::kBaseline, LaneIsa::kAvx2, LaneIsa::kAvx512})
    if (splkeeper::sim::lane_isa(isa) == isa) isas.push_back(isa);
  return isas;
}

inline std::string lane_isa_test_name(const ::testing::TestParamInfo<splkeeper::sim::LaneIsa>& info) {
  return splkeeper::sim::lane_isa_name(info.param);
}

// n tasks built alike, task i seeded with the stream (seed, i): made twice, the same scenes for
// stepping alone and in lanes.
template <class Task, class... Args>
std::vector<Task> seeded_tasks(int n, std::uint64_t seed, const Args&... args) {
  std::vector<Task> tasks;
  tasks.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    tasks.emplace_back(args...);
    tasks.back().seed(seed, static_cast<std::uint64_t>(i));
  }
  return tasks;
}

// The same bits: what a lane must hold for its scene (plain structs of numbers, no padding).
template <class T>
bool same_bits(const T& a, const T& b) {
  return std::memcmp(&a, &b, sizeof(T)) == 0;
}

}  // namespace splkeeper_tests

namespace splkeeper::sim {
// How GoogleTest prints a parameter (found by argument-dependent lookup).
inline void PrintTo(LaneIsa isa, std::ostream* os) { *os << lane_isa_name(isa); }
}  // namespace splkeeper::sim
