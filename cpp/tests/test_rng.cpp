// The project's RNG: reproducible per (seed, stream), independent streams, and the moments and
// ranges its users (scene sampling, exploration) rely on.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "splkeeper/sim/rng.hpp"
#include "splkeeper/sim/rng_lanes.hpp"
#include "lane_testing.hpp"

namespace {

using splkeeper::sim::Rng;
using splkeeper::sim::RngLanes;

TEST(RngTest, SameSeedAndStreamGiveIdenticalSequences) {
  Rng a(42, 3), b(42, 3);
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(a.next_u64(), b.next_u64()) << "draw " << i;
  }
  // Mixed draws, including the cached second normal, stay in lockstep.
  for (int i = 0; i < 1000; ++i) {
    ASSERT_EQ(a.normal(), b.normal());
    ASSERT_EQ(a.uniform(), b.uniform());
    ASSERT_EQ(a.uniform_int(17), b.uniform_int(17));
  }
}

TEST(RngTest, ReseedingRestartsTheSequence) {
  Rng a(7, 1);
  std::vector<double> first;
  for (int i = 0; i < 5; ++i) first.push_back(a.normal());
  a.seed(7, 1);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(a.normal(), first[i]) << "draw " << i;
}

TEST(RngTest, DifferentStreamsAndSeedsDiffer) {
  const int n = 64;
  auto draws = [n](std::uint64_t seed, std::uint64_t stream) {
    Rng r(seed, stream);
    std::vector<std::uint64_t> v(n);
    for (auto& x : v) x = r.next_u64();
    return v;
  };
  const auto base = draws(5, 0);
  for (const auto& other : {draws(5, 1), draws(5, 2), draws(6, 0), draws(0, 5)}) {
    int equal = 0;
    for (int i = 0; i < n; ++i) equal += other[i] == base[i];
    EXPECT_EQ(equal, 0);
  }
}

TEST(RngTest, StreamsOfABatchAreUncorrelated) {
  // Env i of a batch uses stream i: neighbouring streams must not be correlated.
  Rng a(123, 0), b(123, 1);
  const int n = 100000;
  double sum_ab = 0.0;
  for (int i = 0; i < n; ++i) sum_ab += a.normal() * b.normal();
  EXPECT_NEAR(sum_ab / n, 0.0, 0.02);
}

TEST(RngTest, UniformLiesInUnitIntervalWithUniformMoments) {
  Rng r(1, 0);
  const int n = 100000;
  double sum = 0.0, sum2 = 0.0;
  int below_tenth = 0;
  for (int i = 0; i < n; ++i) {
    const double u = r.uniform();
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    sum2 += u * u;
    below_tenth += u < 0.1;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.5, 0.005);
  EXPECT_NEAR(var, 1.0 / 12.0, 0.002);
  EXPECT_NEAR(below_tenth / static_cast<double>(n), 0.1, 0.005);
}

TEST(RngTest, UniformRangeRespectsBounds) {
  Rng r(2, 0);
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 20000; ++i) {
    const double u = r.uniform(-1500.0, 800.0);
    ASSERT_GE(u, -1500.0);
    ASSERT_LT(u, 800.0);
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  EXPECT_LT(lo, -1490.0);
  EXPECT_GT(hi, 790.0);
}

TEST(RngTest, NormalHasZeroMeanUnitVarianceAndGaussianTails) {
  Rng r(3, 0);
  const int n = 100000;
  double sum = 0.0, sum2 = 0.0, sum4 = 0.0;
  int within_one = 0;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    ASSERT_TRUE(std::isfinite(z));
    sum += z;
    sum2 += z * z;
    sum4 += z * z * z * z;
    within_one += std::abs(z) < 1.0;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  EXPECT_NEAR(mean, 0.0, 0.015);  // standard error 0.003
  EXPECT_NEAR(var, 1.0, 0.02);    // standard error 0.0045
  EXPECT_NEAR(sum4 / n, 3.0, 0.1);  // Gaussian kurtosis
  EXPECT_NEAR(within_one / static_cast<double>(n), 0.6827, 0.006);
}

TEST(RngTest, NormalTailsHaveGaussianMass) {
  // Percept noise and start positions rely on the tails as much as on the bulk.
  Rng r(6, 0);
  const int n = 400000;
  // |z| beyond 1.5, 2, 3, and 3.5 and 4 (past the ziggurat's base layer at 3.44).
  int beyond[5] = {0, 0, 0, 0, 0};
  int negative = 0;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    const double a = std::abs(z);
    beyond[0] += a > 1.5;
    beyond[1] += a > 2.0;
    beyond[2] += a > 3.0;
    beyond[3] += a > 3.5;
    beyond[4] += a > 4.0;
    negative += z < 0.0;
  }
  const double expected[5] = {0.133614, 0.0455003, 0.0026998, 0.00046527, 0.000063342};
  for (int k = 0; k < 5; ++k) {
    const double mean = expected[k] * n, sd = std::sqrt(mean);
    EXPECT_NEAR(beyond[k], mean, 5.0 * sd) << "tail " << k;
  }
  EXPECT_NEAR(negative, n / 2, 5.0 * std::sqrt(n / 4.0));
}

TEST(RngTest, NormalDensityMatchesInNarrowBins) {
  // A histogram against the Gaussian CDF: catches a wrong layer or wedge of the sampler.
  Rng r(8, 0);
  const int n = 2000000, bins = 40;
  const double lo = -4.0, width = 8.0 / bins;
  std::vector<int> counts(bins, 0);
  for (int i = 0; i < n; ++i) {
    const double z = r.normal();
    const int b = static_cast<int>(std::floor((z - lo) / width));
    if (b >= 0 && b < bins) ++counts[b];
  }
  double chi2 = 0.0;
  for (int b = 0; b < bins; ++b) {
    const double a = lo + b * width, c = a + width;
    const double p = 0.5 * (std::erf(c / std::sqrt(2.0)) - std::erf(a / std::sqrt(2.0)));
    const double e = p * n;
    chi2 += (counts[b] - e) * (counts[b] - e) / e;
  }
  // 40 bins: chi-square mean about 40, sd about 9; 80 is far in the tail.
  EXPECT_LT(chi2, 80.0);
}

TEST(RngTest, NormalWithMeanAndSigmaIsScaled) {
  Rng r(4, 0);
  const int n = 100000;
  double sum = 0.0, sum2 = 0.0;
  for (int i = 0; i < n; ++i) {
    const double z = r.normal(250.0, 40.0);
    sum += z;
    sum2 += z * z;
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 250.0, 0.6);
  EXPECT_NEAR(sd, 40.0, 0.8);
}

TEST(RngTest, UniformIntStaysInRangeAndHitsEveryValue) {
  Rng r(5, 0);
  for (std::uint32_t n : {1u, 2u, 7u, 125u}) {
    std::vector<int> counts(n, 0);
    const int draws = 2000 * static_cast<int>(n);
    for (int i = 0; i < draws; ++i) {
      const std::uint32_t k = r.uniform_int(n);
      ASSERT_LT(k, n);
      ++counts[k];
    }
    for (std::uint32_t k = 0; k < n; ++k) {
      // 2000 expected per value, standard deviation about 45.
      EXPECT_NEAR(counts[k], 2000, 250) << "n = " << n << ", value " << k;
    }
  }
}

TEST(RngTest, AConversionOfTheTop53BitsIsExact) {
  // unit_of builds the double from two halves; it must equal the plain conversion everywhere,
  // including both ends of the range.
  Rng r(8, 0);
  for (const std::uint64_t bits : {std::uint64_t{0}, ~std::uint64_t{0}, std::uint64_t{1} << 11, std::uint64_t{0x7FF}}) {
    ASSERT_EQ(Rng::unit_of(bits), static_cast<double>(bits >> 11) * 0x1.0p-53);
  }
  for (int i = 0; i < 100000; ++i) {
    const std::uint64_t bits = r.next_u64();
    ASSERT_EQ(Rng::unit_of(bits), static_cast<double>(bits >> 11) * 0x1.0p-53) << bits;
  }
}

class RngLanesTest : public ::testing::TestWithParam<splkeeper::sim::LaneIsa> {};

TEST_P(RngLanesTest, EveryLaneDrawsWhatItsOwnGeneratorWould) {
  // 37 streams (not a multiple of any vector width), a changing third of them idle each round,
  // and enough rounds that many lanes miss the ziggurat's rectangles and draw again.
  const splkeeper::sim::LaneIsa isa = GetParam();
  const int n = 37, rounds = 600;
  RngLanes lanes;
  lanes.resize(n);
  std::vector<Rng> alone;
  for (int i = 0; i < n; ++i) {
    alone.emplace_back(21, i);
    lanes.load(i, alone[i]);
  }
  std::vector<double> take(n), first(n), second(n);
  int drawn = 0, beyond_rectangles = 0;
  for (int round = 0; round < rounds; ++round) {
    for (int i = 0; i < n; ++i) take[i] = (i + round) % 3 != 0 ? 1.0 : 0.0;
    lanes.normal_pairs(0, n, take.data(), first.data(), second.data(), isa);
    for (int i = 0; i < n; ++i) {
      if (take[i] == 0.0) continue;
      Rng peek = alone[i];
      double unused;
      beyond_rectangles += !Rng::ziggurat_rectangle(peek.next_u64(), unused);
      ASSERT_EQ(first[i], alone[i].normal()) << "lane " << i << " round " << round;
      ASSERT_EQ(second[i], alone[i].normal()) << "lane " << i << " round " << round;
      ++drawn;
    }
  }
  // Idle lanes kept their state: every stream goes on as its generator does.
  for (int i = 0; i < n; ++i) {
    Rng back;
    lanes.store(i, back);
    ASSERT_EQ(back.next_u64(), alone[i].next_u64()) << "lane " << i;
  }
  EXPECT_GT(drawn, n * rounds / 2);
  EXPECT_GT(beyond_rectangles, 100);  // about 2.7 % of first draws
}

INSTANTIATE_TEST_SUITE_P(InstructionSets, RngLanesTest, ::testing::ValuesIn(splkeeper_tests::lane_isas()),
                         splkeeper_tests::lane_isa_test_name);

}  // namespace
