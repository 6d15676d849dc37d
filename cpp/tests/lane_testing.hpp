// What the lane tests share: the instruction sets they run on (the baseline and each SIMD build
// this CPU runs; on a CPU without AVX-512, asking for it would only run the AVX2 build again),
// and equality bit for bit.
#pragma once

#include <gtest/gtest.h>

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
