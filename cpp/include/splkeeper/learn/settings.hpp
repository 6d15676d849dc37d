// The learner's settings, each declared once: key, kind, default, valid range and help.
//
// visit_settings() lists every setting of the feature coder, the SARSA(lambda) learner and the
// observation transform, in the order users read them, as visit_params does for configs. The
// default is the field's initialiser and the kind follows from its type (number, integer, bool,
// word, per-dimension integers, matrix, list). validate() checks the ranges from it; the
// bindings read settings dicts and export it (Python's SarsaSettings, CLI flags and docs).
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "splkeeper/learn/features.hpp"

namespace splkeeper::learn {

// How a visit raises the eligibility of the visited (feature, action) pairs.
enum class TraceType {
  // z <- phi_i when |phi_i| >= |z| (z = 1 for binary features; Singh & Sutton 1996).
  kReplacing,
  // z <- z + phi_i (the classic trace; can exceed 1 on revisits).
  kAccumulating,
};

// The behaviour policy of the learner.
enum class Exploration {
  // A uniformly random action with probability epsilon, else greedy.
  kEpsilonGreedy,
  // Boltzmann: P(a) proportional to exp(Q(s, a) / temperature).
  kSoftmax,
};

// The coder that turns observations into features.
enum class FeatureKind { kTile, kRbf };

// The words of an enum setting, in the order of its values.
template <class E>
struct Words;
template <>
struct Words<TraceType> {
  static constexpr const char* kNames[] = {"replacing", "accumulating"};
};
template <>
struct Words<Exploration> {
  static constexpr const char* kNames[] = {"epsilon_greedy", "softmax"};
};
template <>
struct Words<FeatureKind> {
  static constexpr const char* kNames[] = {"tile", "rbf"};
};

// The words of E for messages, e.g. "replacing, accumulating".
template <class E>
std::string words_of() {
  std::string list;
  for (const char* word : Words<E>::kNames) list += (list.empty() ? "" : ", ") + std::string(word);
  return list;
}

// A setting's valid interval; each end closed ([) or open ((), infinite ends open.
struct Range {
  enum End { kClosed, kOpen };
  double low;
  double high;
  End low_end = kClosed;
  End high_end = kClosed;

  bool contains(double v) const {
    return (low_end == kOpen ? v > low : v >= low) && (high_end == kOpen ? v < high : v <= high);
  }
  // E.g. "(0, 1]", "[0, 4294967295]", "(-inf, inf)".
  std::string text() const {
    return std::string(low_end == kOpen ? "(" : "[") + number(low) + ", " + number(high) +
           (high_end == kOpen ? ")" : "]");
  }
  // Integral values in full (4294967295, not 4.29497e+09), others as the stream writes them.
  static std::string number(double x) {
    std::ostringstream out;
    if (std::isfinite(x) && x == std::floor(x) && std::fabs(x) < 9.0e15) out << static_cast<long long>(x);
    else out << x;
    return out.str();
  }
};

// Ranges several settings share: probabilities, per-episode decay factors, positive reals, any
// finite number, uint32 counts and grid sizes per dimension.
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();
inline constexpr Range kUnitInterval{0.0, 1.0};
inline constexpr Range kDecayFactor{0.0, 1.0, Range::kOpen};
inline constexpr Range kPositive{0.0, kInfinity, Range::kOpen, Range::kOpen};
inline constexpr Range kAnyNumber{-kInfinity, kInfinity, Range::kOpen, Range::kOpen};
inline constexpr Range kUint32{0.0, 4294967295.0};
inline constexpr Range kGridSize{1.0, 1.0e6};

// Integers for every observation dimension: `all` for each, or one each when `each` is given.
struct PerDimension {
  int all;
  std::vector<int> each;

  // The value of every one of `dims` dimensions (`each` as given: its length is the caller's check).
  std::vector<int> for_dims(int dims) const {
    return each.empty() ? std::vector<int>(static_cast<std::size_t>(dims), all) : each;
  }
};

// Settings of SarsaLambda; keys, ranges and help in visit_settings below.
struct SarsaConfig {
  double alpha = 0.1;
  double gamma = 0.99;
  double lambda = 0.9;
  TraceType trace = TraceType::kReplacing;
  bool clear_other_actions = false;
  Exploration exploration = Exploration::kEpsilonGreedy;
  double epsilon_start = 0.2;
  double epsilon_decay = 0.995;
  double epsilon_min = 0.0;
  double temperature_start = 1.0;
  double temperature_decay = 0.995;
  double temperature_min = 0.01;
  double initial_weight = 0.0;
  double trace_threshold = 1e-4;
  std::uint32_t max_traces = 0;
};

// Every learner setting: feature coder, SARSA(lambda) and observation transform.
struct LearnerSettings {
  FeatureKind features = FeatureKind::kTile;
  // num_tilings and memory_size; the bounds and tiles are set per observation by the caller.
  TileCoderConfig tiles;
  PerDimension tiles_per_dim{8, {}};
  PerDimension rbf_centers{6, {}};
  // width_factor, cutoff_sigmas and normalize; bounds and centres set per observation.
  RbfConfig rbf;
  SarsaConfig sarsa;
  std::vector<std::vector<double>> transform;  // rows of M; empty = identity
  std::vector<double> transform_low;
  std::vector<double> transform_high;
};

// Lists SarsaConfig's settings: v(key, field, range, help), or v(key, field, help) for bools and
// words (enum fields, whose words are Words<E>::kNames).
template <class V>
void visit_settings(SarsaConfig& c, V&& v) {
  v("alpha", c.alpha, Range{0.0, 1.0, Range::kOpen},
    "step size per unit of active features (each update uses alpha / sum of squared features)");
  v("gamma", c.gamma, kUnitInterval, "discount factor per decision");
  v("lambda", c.lambda, kUnitInterval, "eligibility trace decay per decision (0: SARSA(0), 1: Monte-Carlo-like)");
  v("trace", c.trace, "eligibility traces: replacing (Singh & Sutton 1996) or accumulating");
  v("clear_other_actions", c.clear_other_actions,
    "replacing traces: zero the other actions' traces at the visited features");
  v("exploration", c.exploration, "behaviour policy: epsilon-greedy or softmax (Boltzmann)");
  v("epsilon_start", c.epsilon_start, kUnitInterval, "exploration probability of the first episode");
  v("epsilon_decay", c.epsilon_decay, kDecayFactor, "factor applied to epsilon after every finished episode");
  v("epsilon_min", c.epsilon_min, kUnitInterval, "floor of the decayed epsilon (at most epsilon_start)");
  v("temperature_start", c.temperature_start, kPositive,
    "softmax temperature of the first episode, units of Q (reward)");
  v("temperature_decay", c.temperature_decay, kDecayFactor,
    "factor applied to the temperature after every finished episode");
  v("temperature_min", c.temperature_min, kPositive,
    "floor of the decayed temperature, units of Q (at most temperature_start)");
  v("initial_weight", c.initial_weight, kAnyNumber,
    "starting value of every weight, units of Q (> 0 is optimistic and drives early exploration)");
  v("trace_threshold", c.trace_threshold, Range{0.0, 1.0, Range::kClosed, Range::kOpen},
    "traces whose magnitude decays below this are dropped");
  v("max_traces", c.max_traces, kUint32,
    "most live traces (0: automatic, from gamma, lambda and trace_threshold); when full the weakest goes");
}

// Lists every learner setting, SarsaConfig's among them, in the order users read them.
template <class V>
void visit_settings(LearnerSettings& s, V&& v) {
  v("features", s.features, "feature coder: tile coding (Sutton's tiles3 style) or Gaussian RBFs on a grid");
  v("num_tilings", s.tiles.num_tilings, Range{1.0, kMaxTilings},
    "tile coding: offset tilings, i.e. active features per state");
  v("tiles_per_dim", s.tiles_per_dim, kGridSize,
    "tile coding: tiles across each observation dimension's bounds (one for all, or one per dimension)");
  v("memory_size", s.tiles.memory_size, kUint32,
    "tile coding: entries of the hashed feature table (0: every tile indexed exactly)");
  v("rbf_centers", s.rbf_centers, kGridSize, "RBF: centres along each dimension (one for all, or one per dimension)");
  v("rbf_width_factor", s.rbf.width_factor, kPositive, "RBF: standard deviation in units of the centre spacing");
  v("rbf_cutoff_sigmas", s.rbf.cutoff_sigmas, kPositive,
    "RBF: centres farther than this many standard deviations are not evaluated");
  v("rbf_normalize", s.rbf.normalize, "RBF: divide the features by their sum");
  visit_settings(s.sarsa, v);
  v("transform", s.transform, kAnyNumber,
    "rows of a matrix M: features are computed on M x instead of the observation x (none: identity)");
  v("transform_low", s.transform_low, kAnyNumber,
    "with transform: lower bounds of M x, one per row, in the units of M x");
  v("transform_high", s.transform_high, kAnyNumber,
    "with transform: upper bounds of M x, one per row, in the units of M x");
}

// Throws std::invalid_argument("agent setting <key> = <value> <complaint>").
template <class T>
[[noreturn]] void refuse_setting(const char* key, const T& value, const std::string& complaint) {
  std::ostringstream message;
  message << "agent setting " << key << " = " << value << " " << complaint;
  throw std::invalid_argument(message.str());
}

// Refuses a value outside its setting's range ("... is out of range (0, 1]").
inline void check_setting(const char* key, double value, const Range& range) {
  if (!range.contains(value)) refuse_setting(key, Range::number(value), "is out of range " + range.text());
}

// The visitor behind validate(): every number, integer, entry and word within its declaration.
struct SettingChecker {
  template <class T>
  void operator()(const char* key, const T& value, const Range& range, const char* /*help*/) const {
    if constexpr (std::is_arithmetic_v<T>) {
      check_setting(key, static_cast<double>(value), range);
    } else if constexpr (std::is_same_v<T, PerDimension>) {
      check_setting(key, value.all, range);
      for (int x : value.each) check_setting(key, x, range);
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      for (double x : value) check_setting(key, x, range);
    } else {
      for (const auto& row : value) (*this)(key, row, range, nullptr);
    }
  }
  template <class T>
  void operator()(const char* key, const T& value, const char* /*help*/) const {
    if constexpr (std::is_enum_v<T>) {
      const auto index = static_cast<std::size_t>(value);
      if (index >= std::size(Words<T>::kNames)) refuse_setting(key, index, "must be one of " + words_of<T>());
    }
  }
};

// Throws std::invalid_argument naming the first setting outside its range, e.g.
// "agent setting gamma = 1.5 is out of range [0, 1]", or two that contradict each other.
inline void validate(SarsaConfig c) {
  visit_settings(c, SettingChecker{});
  if (c.clear_other_actions && c.trace != TraceType::kReplacing)
    refuse_setting("clear_other_actions", "true", "needs trace = replacing (clearing is for replacing traces)");
  if (c.epsilon_min > c.epsilon_start)
    refuse_setting("epsilon_min", c.epsilon_min, "must be <= epsilon_start = " + Range::number(c.epsilon_start));
  if (c.temperature_min > c.temperature_start)
    refuse_setting("temperature_min", c.temperature_min,
                   "must be <= temperature_start = " + Range::number(c.temperature_start));
}

// validate() for every learner setting.
inline void validate(LearnerSettings s) {
  visit_settings(s, SettingChecker{});
  validate(s.sarsa);
}

}  // namespace splkeeper::learn
