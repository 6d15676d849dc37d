// Gaussian RBF features: shape, normalisation, cutoff against a dense reference, validation; and
// the FeatureCoder wrapper over both coders.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "splkeeper/learn/features.hpp"
#include "splkeeper/sim/rng.hpp"

namespace {

using splkeeper::learn::FeatureCoder;
using splkeeper::learn::RbfConfig;
using splkeeper::learn::RbfFeatures;
using splkeeper::learn::SparseFeatures;
using splkeeper::learn::TileCoder;
using splkeeper::learn::TileCoderConfig;

std::map<std::uint32_t, double> encode(const RbfFeatures& rbf, const std::vector<double>& x) {
  SparseFeatures phi(rbf.max_active());
  rbf.encode(x.data(), phi);
  std::map<std::uint32_t, double> features;
  for (std::uint32_t k = 0; k < phi.size(); ++k) {
    EXPECT_TRUE(features.emplace(phi.indices()[k], phi.values()[k]).second) << "duplicate index";
  }
  return features;
}

// Every centre of the grid, kept when it lies within the cutoff box, unnormalised.
std::map<std::uint32_t, double> dense_reference(const RbfConfig& config,
                                                const std::vector<double>& x) {
  const std::size_t dims = config.low.size();
  std::uint32_t total = 1;
  for (int c : config.centres_per_dim) total *= static_cast<std::uint32_t>(c);
  std::map<std::uint32_t, double> features;
  for (std::uint32_t j = 0; j < total; ++j) {
    std::uint32_t rest = j;
    double value = 1.0;
    bool inside = true;
    for (std::size_t d = 0; d < dims; ++d) {
      const int centres = config.centres_per_dim[d];
      const std::uint32_t k = rest % centres;
      rest /= centres;
      const double range = config.high[d] - config.low[d];
      const double spacing = centres > 1 ? range / (centres - 1) : range;
      const double centre =
          centres > 1 ? config.low[d] + k * spacing : 0.5 * (config.low[d] + config.high[d]);
      const double sigma = config.width_factor * spacing;
      const double xd = std::min(std::max(x[d], config.low[d]), config.high[d]);
      if (std::fabs(xd - centre) > config.cutoff_sigmas * sigma * (1.0 + 1e-12)) inside = false;
      value *= std::exp(-0.5 * (xd - centre) * (xd - centre) / (sigma * sigma));
    }
    if (inside) features[j] = value;
  }
  return features;
}

RbfConfig grid_config() {
  RbfConfig config;
  config.low = {0.0, -1.0, 100.0};
  config.high = {4.0, 1.0, 300.0};
  config.centres_per_dim = {9, 5, 11};
  config.width_factor = 0.8;
  config.cutoff_sigmas = 2.5;
  return config;
}

void expect_invalid(const RbfConfig& config, const std::string& expected) {
  try {
    RbfFeatures rbf(config);
    ADD_FAILURE() << "no exception, expected one mentioning: " << expected;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
  }
}

TEST(RbfFeaturesTest, ActivationPeaksAtACentreAndFallsOffAsAGaussian) {
  RbfConfig config;
  config.low = {0.0};
  config.high = {4.0};
  config.centres_per_dim = {5};  // centres at 0, 1, 2, 3, 4; sigma = 1
  const RbfFeatures rbf(config);
  const auto at_centre = encode(rbf, {2.0});
  EXPECT_DOUBLE_EQ(at_centre.at(2), 1.0);
  EXPECT_DOUBLE_EQ(at_centre.at(1), std::exp(-0.5));
  EXPECT_DOUBLE_EQ(at_centre.at(4), std::exp(-2.0));
  for (const auto& [index, value] : at_centre) {
    if (index != 2) {
      EXPECT_LT(value, 1.0);
    }
  }
  // Between two centres both are equally active.
  const auto between = encode(rbf, {2.5});
  EXPECT_DOUBLE_EQ(between.at(2), between.at(3));
  EXPECT_DOUBLE_EQ(between.at(2), std::exp(-0.125));
}

TEST(RbfFeaturesTest, MultiDimensionalValuesAndCutoffMatchDenseReference) {
  const RbfConfig config = grid_config();
  const RbfFeatures rbf(config);
  EXPECT_EQ(rbf.num_features(), 9u * 5u * 11u);
  splkeeper::sim::Rng rng(21, 0);
  for (int i = 0; i < 500; ++i) {
    const std::vector<double> x = {rng.uniform(-0.5, 4.5), rng.uniform(-1.2, 1.2),
                                   rng.uniform(90.0, 310.0)};
    const auto got = encode(rbf, x);
    const auto expected = dense_reference(config, x);
    ASSERT_EQ(got.size(), expected.size()) << "point " << i;
    ASSERT_LE(got.size(), rbf.max_active());
    for (const auto& [index, value] : expected) {
      ASSERT_EQ(got.count(index), 1u) << "centre " << index << " missing";
      EXPECT_NEAR(got.at(index), value, 1e-14);
    }
  }
}

TEST(RbfFeaturesTest, CutoffKeepsOnlyCentresWithinItsRadius) {
  RbfConfig config;
  config.low = {0.0, 0.0};
  config.high = {10.0, 10.0};
  config.centres_per_dim = {11, 11};  // spacing 1, sigma 1
  config.cutoff_sigmas = 1.5;
  const RbfFeatures rbf(config);
  EXPECT_EQ(rbf.max_active(), 16u);  // [x - 1.5, x + 1.5] holds up to 4 centres per axis
  EXPECT_EQ(encode(rbf, {5.5, 5.5}).size(), 16u);
  const auto features = encode(rbf, {5.2, 0.0});
  // x: centres 4, 5, 6 (|5.2 - 3.6| > 1.5 excludes 3, 7); y: centres 0 and 1 at the edge.
  EXPECT_EQ(features.size(), 6u);
  for (int cx : {4, 5, 6}) {
    for (int cy : {0, 1}) EXPECT_EQ(features.count(cx + 11 * cy), 1u) << cx << ", " << cy;
  }
  for (const auto& [index, value] : features) {
    EXPECT_GE(value, std::exp(-0.5 * 1.5 * 1.5) * std::exp(-0.5 * 1.5 * 1.5));
  }
}

TEST(RbfFeaturesTest, NormalisedActivationsSumToOne) {
  RbfConfig config = grid_config();
  config.normalize = true;
  const RbfFeatures rbf(config);
  SparseFeatures phi(rbf.max_active());
  splkeeper::sim::Rng rng(22, 0);
  for (int i = 0; i < 500; ++i) {
    const std::vector<double> x = {rng.uniform(-1.0, 5.0), rng.uniform(-1.0, 1.0),
                                   rng.uniform(100.0, 300.0)};
    rbf.encode(x.data(), phi);
    double sum = 0.0;
    for (std::uint32_t k = 0; k < phi.size(); ++k) sum += phi.values()[k];
    EXPECT_NEAR(sum, 1.0, 1e-12);
  }
  // Normalising rescales and keeps the centre the most active.
  const auto features = encode(rbf, {2.0, 0.0, 200.0});
  const std::uint32_t centre = 4 + 9 * 2 + 45 * 5;
  for (const auto& [index, value] : features) {
    if (index != centre) {
      EXPECT_LT(value, features.at(centre));
    }
  }
}

TEST(RbfFeaturesTest, StatesOutsideTheBoundsClipAndSingleCentreSitsMidway) {
  RbfConfig config;
  config.low = {0.0, -2.0};
  config.high = {4.0, 2.0};
  config.centres_per_dim = {5, 1};
  const RbfFeatures rbf(config);
  EXPECT_EQ(encode(rbf, {-3.0, 0.5}), encode(rbf, {0.0, 0.5}));
  EXPECT_EQ(encode(rbf, {9.0, 50.0}), encode(rbf, {4.0, 2.0}));
  EXPECT_DOUBLE_EQ(rbf.centre(1, 0), 0.0);
  EXPECT_DOUBLE_EQ(rbf.sigma(1), 4.0);
  EXPECT_DOUBLE_EQ(encode(rbf, {1.0, 0.0}).at(1), 1.0);
}

TEST(RbfFeaturesTest, InvalidConfigIsRefusedNamingTheField) {
  RbfConfig good;
  good.low = {0.0, 0.0};
  good.high = {1.0, 1.0};
  good.centres_per_dim = {4, 4};
  RbfConfig c = good;
  c.centres_per_dim = {4, 0};
  expect_invalid(c, "centres_per_dim[1] = 0");
  c = good;
  c.high = {0.0, 1.0};
  expect_invalid(c, "high[0] = 0");
  c = good;
  c.width_factor = -1.0;
  expect_invalid(c, "width_factor = -1");
  c = good;
  c.cutoff_sigmas = 0.2;
  expect_invalid(c, "cutoff_sigmas = 0.2");
  c = good;
  c.high = {1.0};
  expect_invalid(c, "high.size() = 1");
  c = good;
  c.centres_per_dim = {1000, 1000};
  c.width_factor = 300.0;
  expect_invalid(c, "cutoff_sigmas = 3");  // thousands of centres per state
}

TEST(FeatureCoderTest, WrapsEitherCoderBehindOneInterface) {
  TileCoderConfig tiles;
  tiles.low = {0.0, 0.0};
  tiles.high = {1.0, 1.0};
  tiles.tiles_per_dim = {5, 5};
  tiles.num_tilings = 4;
  const TileCoder tile_coder(tiles);
  const RbfFeatures rbf(grid_config());
  const FeatureCoder tile_features(tile_coder);
  const FeatureCoder rbf_features(rbf);
  EXPECT_EQ(tile_features.num_features(), tile_coder.num_features());
  EXPECT_EQ(tile_features.max_active(), 4u);
  EXPECT_EQ(tile_features.num_dims(), 2);
  EXPECT_NE(tile_features.tile_coder(), nullptr);
  EXPECT_EQ(tile_features.rbf(), nullptr);
  EXPECT_EQ(rbf_features.num_features(), rbf.num_features());
  EXPECT_EQ(rbf_features.max_active(), rbf.max_active());
  EXPECT_EQ(rbf_features.num_dims(), 3);

  const double x[3] = {0.3, 0.7, 150.0};
  SparseFeatures direct(rbf.max_active());
  SparseFeatures wrapped = rbf_features.make_features();
  rbf.encode(x, direct);
  rbf_features.encode(x, wrapped);
  ASSERT_EQ(wrapped.size(), direct.size());
  for (std::uint32_t k = 0; k < direct.size(); ++k) {
    EXPECT_EQ(wrapped.indices()[k], direct.indices()[k]);
    EXPECT_EQ(wrapped.values()[k], direct.values()[k]);
  }
  SparseFeatures tiles_direct(4);
  SparseFeatures tiles_wrapped = tile_features.make_features();
  tile_coder.encode(x, tiles_direct);
  tile_features.encode(x, tiles_wrapped);
  ASSERT_EQ(tiles_wrapped.size(), 4u);
  for (std::uint32_t k = 0; k < 4; ++k) EXPECT_EQ(tiles_wrapped.indices()[k], tiles_direct.indices()[k]);
}

}  // namespace
