// The learner settings' declaration (learn/settings.hpp): validate() accepts what it declares and
// refuses, naming the setting, what lies beyond; the coders agree with its ranges.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "splkeeper/learn/features.hpp"
#include "splkeeper/learn/sarsa_lambda.hpp"
#include "splkeeper/learn/settings.hpp"

namespace {

using splkeeper::learn::LearnerSettings;
using splkeeper::learn::Range;

// A numeric setting as declared: key, range and whether it takes integers only.
struct Numeric {
  std::string key;
  Range range;
  bool integer;
};

// Collects the numeric settings (numbers and integers) and every key with its help.
struct Collector {
  std::vector<Numeric> numeric;
  std::vector<std::string> keys;
  std::vector<std::string> helps;
  template <class T>
  void operator()(const char* key, T&, const Range& range, const char* help) {
    if constexpr (std::is_arithmetic_v<T>) numeric.push_back({key, range, std::is_integral_v<T>});
    keys.push_back(key);
    helps.push_back(help);
  }
  template <class T>
  void operator()(const char* key, T&, const char* help) {
    keys.push_back(key);
    helps.push_back(help);
  }
};

// Sets the numeric setting `key` to `value`.
struct SetNumeric {
  std::string key;
  double value;
  template <class T>
  void operator()(const char* k, T& field, const Range&, const char*) const {
    if constexpr (std::is_arithmetic_v<T>) {
      if (key == k) field = static_cast<T>(value);
    }
  }
  template <class T>
  void operator()(const char*, T&, const char*) const {}
};

Collector declared() {
  LearnerSettings s;
  Collector c;
  visit_settings(s, c);
  return c;
}

LearnerSettings with(LearnerSettings s, const std::string& key, double value) {
  visit_settings(s, SetNumeric{key, value});
  return s;
}

// The message of validate(s), or "" when it accepts s.
std::string refusal(const LearnerSettings& s) {
  try {
    splkeeper::learn::validate(s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(LearnerSettingsTest, EveryKeyIsDeclaredOnceWithHelp) {
  const Collector c = declared();
  EXPECT_EQ(c.keys.size(), 26u);
  EXPECT_EQ(std::set<std::string>(c.keys.begin(), c.keys.end()).size(), c.keys.size());
  for (std::size_t i = 0; i < c.keys.size(); ++i) EXPECT_GT(std::string(c.helps[i]).size(), 10u) << c.keys[i];
}

TEST(LearnerSettingsTest, DefaultsLieWithinTheirRanges) {
  EXPECT_EQ(refusal(LearnerSettings{}), "");
  EXPECT_NO_THROW(splkeeper::learn::validate(splkeeper::learn::SarsaConfig{}));
}

TEST(LearnerSettingsTest, ValuesJustBeyondARangeAreRefusedNamingTheSettingAndValue) {
  int checked = 0;
  for (const Numeric& n : declared().numeric) {
    const Range& r = n.range;
    std::vector<double> beyond;
    const double step_low = n.integer ? r.low - 1.0 : std::nextafter(r.low, -HUGE_VAL);
    const double step_high = n.integer ? r.high + 1.0 : std::nextafter(r.high, HUGE_VAL);
    if (std::isfinite(r.low)) beyond.push_back(r.low_end == Range::kOpen ? r.low : step_low);
    if (std::isfinite(r.high)) beyond.push_back(r.high_end == Range::kOpen ? r.high : step_high);
    if (!n.integer) beyond.push_back(std::nan(""));
    for (double value : beyond) {
      // Integers beyond their type cannot be stored: the dict reader refuses them (Python tests).
      if (n.integer && (value < 0.0 || value > 2147483647.0)) continue;
      const std::string message = refusal(with(LearnerSettings{}, n.key, value));
      EXPECT_EQ(message.rfind("agent setting " + n.key + " = ", 0), 0u) << n.key << " = " << value << ": " << message;
      EXPECT_NE(message.find("is out of range " + r.text()), std::string::npos) << message;
      ++checked;
    }
  }
  EXPECT_GE(checked, 25);
}

TEST(LearnerSettingsTest, TheLearnersRangesAreTheTextbooks) {
  // Discount and trace decay are probabilities per step, step sizes and decay factors positive.
  const std::vector<std::pair<std::string, double>> refused = {
      {"alpha", 1.5},         {"gamma", 1.01},          {"lambda", -0.1},           {"epsilon_start", 2.0},
      {"epsilon_decay", 0.0}, {"temperature_start", 0.0}, {"temperature_decay", 1.2}, {"temperature_min", 0.0},
      {"trace_threshold", 1.0}, {"num_tilings", 0.0},    {"rbf_width_factor", 0.0}};
  for (const auto& [key, value] : refused) {
    EXPECT_NE(refusal(with(LearnerSettings{}, key, value)).find(key + " = "), std::string::npos) << key;
  }
}

TEST(LearnerSettingsTest, ClosedEndsOfEveryRangeAreAccepted) {
  // epsilon_start = 1 leaves room for every epsilon_min up to its own end.
  const LearnerSettings base = with(LearnerSettings{}, "epsilon_start", 1.0);
  for (const Numeric& n : declared().numeric) {
    const Range& r = n.range;
    if (r.low_end == Range::kClosed) {
      EXPECT_EQ(refusal(with(base, n.key, r.low)), "") << n.key << " = " << r.low;
    }
    if (r.high_end == Range::kClosed && !(n.integer && r.high > 2147483647.0)) {
      EXPECT_EQ(refusal(with(base, n.key, r.high)), "") << n.key << " = " << r.high;
    }
  }
}

TEST(LearnerSettingsTest, RangesReadAsIntervals) {
  EXPECT_EQ(splkeeper::learn::kUnitInterval.text(), "[0, 1]");
  EXPECT_EQ(splkeeper::learn::kDecayFactor.text(), "(0, 1]");
  EXPECT_EQ(splkeeper::learn::kPositive.text(), "(0, inf)");
  EXPECT_EQ(splkeeper::learn::kUint32.text(), "[0, 4294967295]");
  EXPECT_EQ(refusal(with(LearnerSettings{}, "alpha", -1.0)), "agent setting alpha = -1 is out of range (0, 1]");
}

TEST(LearnerSettingsTest, SettingsThatContradictEachOtherAreRefused) {
  LearnerSettings s = with(LearnerSettings{}, "epsilon_min", 0.5);
  EXPECT_EQ(refusal(s), "agent setting epsilon_min = 0.5 must be <= epsilon_start = 0.2");
  EXPECT_EQ(refusal(with(s, "epsilon_start", 0.5)), "");
  s = with(LearnerSettings{}, "temperature_min", 2.0);
  EXPECT_NE(refusal(s).find("temperature_min = 2 must be <= temperature_start = 1"), std::string::npos);
  s = LearnerSettings{};
  s.sarsa.trace = splkeeper::learn::TraceType::kAccumulating;
  s.sarsa.clear_other_actions = true;
  EXPECT_NE(refusal(s).find("clear_other_actions"), std::string::npos);
}

TEST(LearnerSettingsTest, AWordOutsideItsEnumIsRefusedListingTheWords) {
  LearnerSettings s;
  s.sarsa.exploration = static_cast<splkeeper::learn::Exploration>(7);
  EXPECT_EQ(refusal(s), "agent setting exploration = 7 must be one of epsilon_greedy, softmax");
  s = LearnerSettings{};
  s.features = static_cast<splkeeper::learn::FeatureKind>(2);
  EXPECT_NE(refusal(s).find("features = 2 must be one of tile, rbf"), std::string::npos);
}

TEST(LearnerSettingsTest, PerDimensionEntriesAndTransformEntriesAreChecked) {
  LearnerSettings s;
  s.tiles_per_dim.each = {4, 0, 4};
  EXPECT_EQ(refusal(s), "agent setting tiles_per_dim = 0 is out of range [1, 1000000]");
  EXPECT_EQ(s.rbf_centers.for_dims(3), std::vector<int>({6, 6, 6}));
  s = LearnerSettings{};
  s.transform = {{1.0, 0.0}, {0.0, std::nan("")}};
  EXPECT_NE(refusal(s).find("agent setting transform = nan"), std::string::npos);
}

TEST(LearnerSettingsTest, TheDeclaredTilingRangeIsWhatTheTileCoderTakes) {
  Range tilings{0.0, 0.0};
  for (const Numeric& n : declared().numeric) {
    if (n.key == "num_tilings") tilings = n.range;
  }
  splkeeper::learn::TileCoderConfig config;
  config.low = {0.0};
  config.high = {1.0};
  config.tiles_per_dim = {1};
  config.num_tilings = static_cast<int>(tilings.high);
  EXPECT_NO_THROW(splkeeper::learn::TileCoder{config});
  config.num_tilings = static_cast<int>(tilings.high) + 1;
  EXPECT_THROW(splkeeper::learn::TileCoder{config}, std::invalid_argument);
  config.num_tilings = static_cast<int>(tilings.low);
  EXPECT_NO_THROW(splkeeper::learn::TileCoder{config});
}

}  // namespace
