// Tile coder: indices against a plain reference, sparsity, generalisation, clipping, validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "splkeeper/learn/features.hpp"
#include "splkeeper/sim/rng.hpp"

namespace {

using splkeeper::learn::SparseFeatures;
using splkeeper::learn::TileCoder;
using splkeeper::learn::TileCoderConfig;

// Sutton's tiles3 written out plainly: quantise each coordinate to 1/num_tilings of a tile, shift
// tiling t by t * (2d + 1) such steps along dimension d (modulo one tile), divide by num_tilings.
std::vector<std::uint32_t> reference_tiles(const TileCoder& coder, const TileCoderConfig& config,
                                           const std::vector<double>& x) {
  const int n = config.num_tilings;
  const std::size_t dims = config.low.size();
  std::vector<std::uint32_t> result;
  for (int t = 0; t < n; ++t) {
    std::vector<std::int32_t> coords(dims);
    for (std::size_t d = 0; d < dims; ++d) {
      const double clipped = std::min(std::max(x[d], config.low[d]), config.high[d]);
      const double tile_width = (config.high[d] - config.low[d]) / config.tiles_per_dim[d];
      long q = static_cast<long>(std::floor((clipped - config.low[d]) / tile_width * n));
      q = std::min<long>(q, static_cast<long>(config.tiles_per_dim[d]) * n);
      const long offset = (static_cast<long>(t) * (2 * static_cast<long>(d) + 1)) % n;
      coords[d] = static_cast<std::int32_t>((q + offset) / n);
    }
    if (config.memory_size == 0) {
      // Exact indexing: tiling-major, then mixed radix with tiles_per_dim + 1 tiles per axis.
      std::uint32_t tiles_per_tiling = 1;
      for (std::size_t d = 0; d < dims; ++d) tiles_per_tiling *= config.tiles_per_dim[d] + 1;
      std::uint32_t index = 0;
      for (std::size_t d = dims; d-- > 0;) {
        index = index * (config.tiles_per_dim[d] + 1) + coords[d];
      }
      result.push_back(static_cast<std::uint32_t>(t) * tiles_per_tiling + index);
    } else {
      result.push_back(coder.index_of(t, coords.data()));
    }
  }
  return result;
}

std::vector<std::uint32_t> encode(const TileCoder& coder, const std::vector<double>& x) {
  SparseFeatures phi(coder.max_active());
  coder.encode(x.data(), phi);
  return std::vector<std::uint32_t>(phi.indices(), phi.indices() + phi.size());
}

int shared_features(const TileCoder& coder, const std::vector<double>& a,
                    const std::vector<double>& b) {
  std::vector<std::uint32_t> fa = encode(coder, a);
  std::vector<std::uint32_t> fb = encode(coder, b);
  std::sort(fa.begin(), fa.end());
  std::sort(fb.begin(), fb.end());
  std::vector<std::uint32_t> common;
  std::set_intersection(fa.begin(), fa.end(), fb.begin(), fb.end(), std::back_inserter(common));
  return static_cast<int>(common.size());
}

// Tile widths and offsets that are powers of two, so reference and coder round identically even
// on tile boundaries.
TileCoderConfig binary_friendly_config(std::uint32_t memory_size) {
  TileCoderConfig config;
  config.low = {-2.0, 0.0, 10.0};
  config.high = {6.0, 1.0, 42.0};
  config.tiles_per_dim = {8, 4, 2};
  config.num_tilings = 8;
  config.memory_size = memory_size;
  return config;
}

std::vector<double> random_point(splkeeper::sim::Rng& rng, const TileCoderConfig& config,
                                 double margin) {
  std::vector<double> x(config.low.size());
  for (std::size_t d = 0; d < x.size(); ++d) {
    const double range = config.high[d] - config.low[d];
    x[d] = rng.uniform(config.low[d] - margin * range, config.high[d] + margin * range);
  }
  return x;
}

void expect_invalid(const TileCoderConfig& config, const std::string& expected) {
  try {
    TileCoder coder(config);
    ADD_FAILURE() << "no exception, expected one mentioning: " << expected;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(TileCoderTest, ExactIndicesMatchReferenceIncludingBoundariesAndOutside) {
  const TileCoderConfig config = binary_friendly_config(0);
  const TileCoder coder(config);
  splkeeper::sim::Rng rng(7, 0);
  for (int i = 0; i < 5000; ++i) {
    const std::vector<double> x = random_point(rng, config, 0.2);
    ASSERT_EQ(encode(coder, x), reference_tiles(coder, config, x)) << "point " << i;
  }
  // Points on the quantisation grid hit every tile and offset boundary exactly.
  for (double a = -2.5; a <= 6.5; a += 0.125) {
    for (double b = -0.25; b <= 1.25; b += 1.0 / 32.0) {
      const std::vector<double> x = {a, b, 10.0 + 4.0 * (a + 2.0)};
      ASSERT_EQ(encode(coder, x), reference_tiles(coder, config, x)) << a << ", " << b;
    }
  }
}

TEST(TileCoderTest, HashedIndicesMatchReference) {
  const TileCoderConfig config = binary_friendly_config(4096);
  const TileCoder coder(config);
  splkeeper::sim::Rng rng(8, 0);
  for (int i = 0; i < 5000; ++i) {
    const std::vector<double> x = random_point(rng, config, 0.2);
    ASSERT_EQ(encode(coder, x), reference_tiles(coder, config, x)) << "point " << i;
  }
}

TEST(TileCoderTest, IndicesMatchReferenceForArbitraryBounds) {
  TileCoderConfig config;
  config.low = {-1500.0, -90.0, 0.0, -3.3};
  config.high = {1500.0, 90.0, 2250.0, 7.1};
  config.tiles_per_dim = {10, 7, 13, 5};
  config.num_tilings = 16;
  for (std::uint32_t memory_size : {0u, 1u << 16}) {
    config.memory_size = memory_size;
    const TileCoder coder(config);
    splkeeper::sim::Rng rng(9, memory_size);
    for (int i = 0; i < 5000; ++i) {
      const std::vector<double> x = random_point(rng, config, 0.1);
      ASSERT_EQ(encode(coder, x), reference_tiles(coder, config, x)) << "point " << i;
    }
  }
}

TEST(TileCoderTest, TilingsAreDisplacedByOddMultiplesAsInSuttonBarto) {
  // 2-D, one tile per axis, 4 tilings: tiling t is shifted by t * (1, 3) quarters of a tile
  // (mod 1), so at (0.5, 0.5) the tile coordinates are c0 = (0, 0, 1, 1), c1 = (0, 1, 1, 0).
  TileCoderConfig config;
  config.low = {0.0, 0.0};
  config.high = {1.0, 1.0};
  config.tiles_per_dim = {1, 1};
  config.num_tilings = 4;
  const TileCoder coder(config);
  // Exact index = 4 * t + c0 + 2 * c1 (two tiles per axis per tiling).
  EXPECT_EQ(encode(coder, {0.5, 0.5}), (std::vector<std::uint32_t>{0, 6, 11, 13}));
}

TEST(TileCoderTest, EveryStateActivatesExactlyNumTilingsDistinctUnitFeatures) {
  for (std::uint32_t memory_size : {0u, 64u, 4096u}) {
    const TileCoderConfig config = binary_friendly_config(memory_size);
    const TileCoder coder(config);
    SparseFeatures phi(coder.max_active());
    splkeeper::sim::Rng rng(10, memory_size);
    for (int i = 0; i < 2000; ++i) {
      const std::vector<double> x = random_point(rng, config, 0.3);
      coder.encode(x.data(), phi);
      ASSERT_EQ(phi.size(), 8u);
      EXPECT_TRUE(phi.is_binary());
      EXPECT_DOUBLE_EQ(phi.squared_norm(), 8.0);
      std::set<std::uint32_t> distinct(phi.indices(), phi.indices() + phi.size());
      EXPECT_EQ(distinct.size(), 8u) << "memory_size " << memory_size;
      for (std::uint32_t k = 0; k < phi.size(); ++k) {
        EXPECT_LT(phi.indices()[k], coder.num_features());
        EXPECT_EQ(phi.values()[k], 1.0);
      }
    }
  }
  // Exact mode: one feature per tile of every tiling, each tiling one tile wider per axis.
  EXPECT_EQ(TileCoder(binary_friendly_config(0)).num_features(), 8u * 9u * 5u * 3u);
  EXPECT_EQ(TileCoder(binary_friendly_config(4096)).num_features(), 4096u);
}

TEST(TileCoderTest, NearbyStatesShareMostFeaturesFarStatesNone) {
  TileCoderConfig config;
  config.low = {0.0, 0.0};
  config.high = {10.0, 10.0};
  config.tiles_per_dim = {10, 10};  // tile width 1
  config.num_tilings = 8;
  const TileCoder coder(config);
  splkeeper::sim::Rng rng(11, 0);
  for (int i = 0; i < 1000; ++i) {
    const std::vector<double> x = {rng.uniform(1.0, 8.0), rng.uniform(1.0, 8.0)};
    // Tiling boundaries along an axis are 1/8 tile apart, one tiling each, so a move shorter than
    // m/8 tile crosses at most m of them.
    EXPECT_GE(shared_features(coder, x, {x[0] + 0.01, x[1]}), 7);
    EXPECT_GE(shared_features(coder, x, {x[0], x[1] + 0.12}), 7);
    EXPECT_GE(shared_features(coder, x, {x[0] + 0.37, x[1]}), 5);
    // More than a tile apart: no tile can hold both.
    EXPECT_EQ(shared_features(coder, x, {x[0] + 1.01, x[1]}), 0);
    EXPECT_EQ(shared_features(coder, x, {x[0] + 1.5, x[1] - 1.5}), 0);
  }
  // Generalisation falls off with distance (a coarse-coding kernel, not a cliff).
  double previous = 9.0;
  for (double distance : {0.0, 0.25, 0.5, 0.75, 1.0}) {
    double shared = 0.0;
    for (int i = 0; i < 400; ++i) {
      const std::vector<double> x = {rng.uniform(1.0, 8.0), rng.uniform(1.0, 8.0)};
      shared += shared_features(coder, x, {x[0] + distance, x[1]});
    }
    shared /= 400.0;
    EXPECT_LT(shared, previous) << "distance " << distance;
    previous = shared;
  }
  EXPECT_LT(previous, 0.5);
}

TEST(TileCoderTest, HashedFarStatesRarelyShareFeatures) {
  TileCoderConfig config;
  config.low = {0.0, 0.0, 0.0};
  config.high = {1.0, 1.0, 1.0};
  config.tiles_per_dim = {20, 20, 20};
  config.num_tilings = 8;
  config.memory_size = 1u << 20;
  const TileCoder coder(config);
  splkeeper::sim::Rng rng(12, 0);
  int shared = 0;
  for (int i = 0; i < 2000; ++i) {
    const std::vector<double> a = {rng.uniform(), rng.uniform(), rng.uniform(0.0, 0.4)};
    const std::vector<double> b = {rng.uniform(), rng.uniform(), rng.uniform(0.6, 1.0)};
    shared += shared_features(coder, a, b);
  }
  EXPECT_LE(shared, 5);  // 16000 pairs of tiles in 2^17-entry chunks: about 0.1 expected
}

TEST(TileCoderTest, StatesOutsideTheBoundsClipToThem) {
  const TileCoderConfig config = binary_friendly_config(0);
  const TileCoder coder(config);
  EXPECT_EQ(encode(coder, {-100.0, 0.5, 20.0}), encode(coder, {-2.0, 0.5, 20.0}));
  EXPECT_EQ(encode(coder, {1e9, 0.5, 20.0}), encode(coder, {6.0, 0.5, 20.0}));
  EXPECT_EQ(encode(coder, {1.0, -0.001, 1e300}), encode(coder, {1.0, 0.0, 42.0}));
  EXPECT_EQ(encode(coder, {std::numeric_limits<double>::infinity(), 2.0, -1e300}),
            encode(coder, {6.0, 1.0, 10.0}));
  // NaN maps to the lower bound instead of an invalid index.
  EXPECT_EQ(encode(coder, {std::nan(""), 0.5, 20.0}), encode(coder, {-2.0, 0.5, 20.0}));
}

TEST(TileCoderTest, FloatObservationsEncodeLikeTheirDoubleValues) {
  const TileCoderConfig config = binary_friendly_config(4096);
  const TileCoder coder(config);
  splkeeper::sim::Rng rng(13, 0);
  SparseFeatures from_float(coder.max_active());
  for (int i = 0; i < 500; ++i) {
    const std::vector<double> x = random_point(rng, config, 0.1);
    const float xf[3] = {static_cast<float>(x[0]), static_cast<float>(x[1]),
                         static_cast<float>(x[2])};
    coder.encode(xf, from_float);
    const std::vector<double> widened = {xf[0], xf[1], xf[2]};
    EXPECT_EQ(std::vector<std::uint32_t>(from_float.indices(),
                                         from_float.indices() + from_float.size()),
              encode(coder, widened));
  }
}

TEST(TileCoderTest, ResolutionIsPerDimension) {
  TileCoderConfig config;
  config.low = {0.0, 0.0};
  config.high = {1.0, 1.0};
  config.tiles_per_dim = {2, 8};
  config.num_tilings = 1;
  const TileCoder coder(config);
  // Half-unit tiles along x, eighth-unit tiles along y.
  EXPECT_EQ(encode(coder, {0.1, 0.1}), encode(coder, {0.4, 0.1}));
  EXPECT_NE(encode(coder, {0.1, 0.1}), encode(coder, {0.1, 0.4}));
  EXPECT_EQ(encode(coder, {0.1, 0.13}), encode(coder, {0.2, 0.24}));
}

TEST(TileCoderTest, InvalidConfigIsRefusedNamingTheField) {
  TileCoderConfig good;
  good.low = {0.0, 0.0};
  good.high = {1.0, 1.0};
  good.tiles_per_dim = {4, 4};
  TileCoderConfig c = good;
  c.tiles_per_dim = {4, 0};
  expect_invalid(c, "tiles_per_dim[1] = 0 must be >= 1");
  c = good;
  c.high = {1.0, -1.0};
  expect_invalid(c, "high[1] = -1");
  c = good;
  c.low = {std::nan(""), 0.0};
  expect_invalid(c, "low[0] = nan");
  c = good;
  c.high = {1.0};
  expect_invalid(c, "high.size() = 1");
  c = good;
  c.tiles_per_dim = {4};
  expect_invalid(c, "tiles_per_dim.size() = 1");
  c = good;
  c.low = {};
  c.high = {};
  c.tiles_per_dim = {};
  expect_invalid(c, "low.size() = 0");
  c = good;
  c.num_tilings = 0;
  expect_invalid(c, "num_tilings = 0");
  c = good;
  c.memory_size = 3;
  expect_invalid(c, "memory_size = 3");
  c = good;
  c.low.assign(8, 0.0);
  c.high.assign(8, 1.0);
  c.tiles_per_dim.assign(8, 20);
  expect_invalid(c, "memory_size = 0");  // 21^8 tiles cannot be indexed exactly
  c.memory_size = 1u << 20;
  EXPECT_NO_THROW(TileCoder{c});
  // Bounds a denormal apart: the tile width underflows and observations would scale to infinity
  // (a policy file the runtime's fuzzing made).
  c = good;
  c.high = {1.0, std::nextafter(0.0, 1.0)};
  expect_invalid(c, "high[1] = 4.94066e-324 must be far enough above low");
}

}  // namespace
