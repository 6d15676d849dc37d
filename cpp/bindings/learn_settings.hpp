// Learner settings from a Python dict: feature coder and SARSA(lambda) configuration.
//
// Keys (all optional; defaults in splkeeper.agents.settings): features ("tile" | "rbf"),
// num_tilings, tiles_per_dim (int or list), memory_size, rbf_centers (int or list),
// rbf_width_factor, rbf_cutoff_sigmas, rbf_normalize, alpha, gamma, lambda, trace
// ("replacing" | "accumulating"), clear_other_actions, exploration ("epsilon_greedy" |
// "softmax"), epsilon_start, epsilon_decay, epsilon_min, temperature_start, temperature_decay,
// temperature_min, initial_weight, trace_threshold, max_traces, transform (rows of a matrix M:
// features are computed on M x) with transform_low / transform_high (bounds of M x). An unknown
// key raises ValueError.
#pragma once

#include <nanobind/nanobind.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "splkeeper/learn/features.hpp"
#include "splkeeper/learn/observation_transform.hpp"
#include "splkeeper/learn/sarsa_lambda.hpp"
#include "splkeeper/sim/params.hpp"

namespace splkeeper::bindings {

namespace nb = nanobind;

class SettingsReader {
 public:
  explicit SettingsReader(nb::dict settings) : settings_(std::move(settings)) {}

  double number(const char* key, double fallback) {
    if (!present(key)) return fallback;
    return checked_number(key, settings_[key]);
  }
  // An integer in [low, high]; a value beyond them is named, never narrowed.
  long long integer(const char* key, long long fallback, long long low, long long high) {
    if (!present(key)) return fallback;
    return checked_integer(key, settings_[key], low, high);
  }
  bool boolean(const char* key, bool fallback) {
    if (!present(key)) return fallback;
    nb::handle v = settings_[key];
    if (!nb::isinstance<nb::bool_>(v)) sim::fail("agent setting ", key, " = ", repr(v), " must be true or false");
    return nb::cast<bool>(v);
  }
  std::string word(const char* key, const std::string& fallback, std::initializer_list<const char*> allowed) {
    if (!present(key)) return fallback;
    nb::handle v = settings_[key];
    if (!nb::isinstance<nb::str>(v)) sim::fail("agent setting ", key, " = ", repr(v), " must be a string");
    const std::string s = nb::cast<std::string>(v);
    for (const char* a : allowed)
      if (s == a) return s;
    std::string list;
    for (const char* a : allowed) list += list.empty() ? a : std::string(", ") + a;
    sim::fail("agent setting ", key, " = '", s, "' must be one of ", list);
  }
  // An int in [1, 1e6] for every dimension, from one int or a list of `dims` ints.
  std::vector<int> per_dim(const char* key, int fallback, int dims) {
    std::vector<int> out(static_cast<std::size_t>(dims), fallback);
    if (!present(key)) return out;
    nb::handle v = settings_[key];
    if (nb::isinstance<nb::int_>(v) && !nb::isinstance<nb::bool_>(v)) {
      out.assign(static_cast<std::size_t>(dims), static_cast<int>(checked_integer(key, v, 1, 1000000)));
      return out;
    }
    if (nb::isinstance<nb::list>(v) || nb::isinstance<nb::tuple>(v)) {
      nb::sequence seq = nb::borrow<nb::sequence>(v);
      if (static_cast<int>(nb::len(seq)) != dims)
        sim::fail("agent setting ", key, " has ", nb::len(seq), " entries; the observation has ", dims, " dimensions");
      for (int i = 0; i < dims; ++i)
        out[static_cast<std::size_t>(i)] = static_cast<int>(checked_integer(key, seq[i], 1, 1000000));
      return out;
    }
    sim::fail("agent setting ", key, " = ", repr(v), " must be an integer or a list of integers");
  }
  // A list of lists of numbers (a matrix, row-major) or nothing.
  std::vector<std::vector<double>> rows(const char* key) {
    std::vector<std::vector<double>> out;
    if (!present(key)) return out;
    nb::handle v = settings_[key];
    if (!(nb::isinstance<nb::list>(v) || nb::isinstance<nb::tuple>(v)))
      sim::fail("agent setting ", key, " = ", repr(v), " must be a list of rows");
    for (nb::handle row : nb::borrow<nb::sequence>(v)) {
      if (!(nb::isinstance<nb::list>(row) || nb::isinstance<nb::tuple>(row)))
        sim::fail("agent setting ", key, " row ", repr(row), " must be a list of numbers");
      std::vector<double> values;
      for (nb::handle x : nb::borrow<nb::sequence>(row)) values.push_back(checked_number(key, x));
      out.push_back(std::move(values));
    }
    return out;
  }
  // A list of numbers or nothing.
  std::vector<double> numbers(const char* key) {
    std::vector<double> out;
    if (!present(key)) return out;
    nb::handle v = settings_[key];
    if (!(nb::isinstance<nb::list>(v) || nb::isinstance<nb::tuple>(v)))
      sim::fail("agent setting ", key, " = ", repr(v), " must be a list of numbers");
    for (nb::handle x : nb::borrow<nb::sequence>(v)) out.push_back(checked_number(key, x));
    return out;
  }
  // Refuses keys nobody asked for.
  void check_all_used() const {
    for (auto item : settings_) {
      const std::string key = nb::cast<std::string>(nb::str(item.first));
      if (!used_.count(key)) sim::fail("unknown agent setting '", key, "'");
    }
  }

 private:
  static long long checked_integer(const char* key, nb::handle v, long long low, long long high) {
    if (nb::isinstance<nb::bool_>(v) || !nb::isinstance<nb::int_>(v))
      sim::fail("agent setting ", key, " = ", repr(v), " must be an integer");
    long long x = 0;
    try {
      x = nb::cast<long long>(v);
    } catch (const std::exception&) {
      sim::fail("agent setting ", key, " = ", repr(v), " is out of range [", low, ", ", high, "]");
    }
    if (x < low || x > high) sim::fail("agent setting ", key, " = ", x, " is out of range [", low, ", ", high, "]");
    return x;
  }
  static double checked_number(const char* key, nb::handle v) {
    if (nb::isinstance<nb::bool_>(v) || !(nb::isinstance<nb::int_>(v) || nb::isinstance<nb::float_>(v)))
      sim::fail("agent setting ", key, " = ", repr(v), " must be a number");
    double x = 0.0;
    try {
      x = nb::cast<double>(nb::float_(v));
    } catch (const nb::python_error&) {
      sim::fail("agent setting ", key, " = ", repr(v), " is beyond the range of a double");
    }
    if (!std::isfinite(x)) sim::fail("agent setting ", key, " = ", x, " must be finite");
    return x;
  }

  bool present(const char* key) {
    used_.insert(key);
    return settings_.contains(key) && !settings_[key].is_none();
  }
  static std::string repr(nb::handle v) { return nb::cast<std::string>(nb::repr(v)); }

  nb::dict settings_;
  std::set<std::string> used_;
};

// The feature coder and learner configuration of a settings dict over observation bounds.
struct LearnerSetup {
  learn::FeatureCoder coder;
  learn::ObservationTransform transform;
  learn::SarsaConfig sarsa;
};

inline LearnerSetup learner_setup_from(nb::dict settings, std::vector<double> low, std::vector<double> high) {
  SettingsReader r(settings);
  const int observation_dims = static_cast<int>(low.size());
  learn::ObservationTransform transform(observation_dims);
  const std::vector<std::vector<double>> matrix = r.rows("transform");
  const std::vector<double> transform_low = r.numbers("transform_low"), transform_high = r.numbers("transform_high");
  if (!matrix.empty()) {
    std::vector<double> flat;
    for (std::size_t i = 0; i < matrix.size(); ++i) {
      if (static_cast<int>(matrix[i].size()) != observation_dims)
        sim::fail("agent setting transform row ", i, " has ", matrix[i].size(), " entries; the observation has ",
                  observation_dims);
      flat.insert(flat.end(), matrix[i].begin(), matrix[i].end());
    }
    if (transform_low.size() != matrix.size() || transform_high.size() != matrix.size())
      sim::fail("agent settings transform_low and transform_high need ", matrix.size(),
                " bounds (one per transform row), got ", transform_low.size(), " and ", transform_high.size());
    transform = learn::ObservationTransform(flat, static_cast<int>(matrix.size()), observation_dims);
    low = transform_low;
    high = transform_high;
  } else if (!transform_low.empty() || !transform_high.empty()) {
    sim::fail("agent settings transform_low / transform_high need a transform");
  }
  const int dims = static_cast<int>(low.size());
  const std::string features = r.word("features", "tile", {"tile", "rbf"});
  learn::TileCoderConfig tiles;
  tiles.low = low;
  tiles.high = high;
  tiles.num_tilings = static_cast<int>(r.integer("num_tilings", 8, 1, 4096));
  tiles.tiles_per_dim = r.per_dim("tiles_per_dim", 8, dims);
  const long long memory = r.integer("memory_size", 0, 0, (1LL << 32) - 1);
  tiles.memory_size = static_cast<std::uint32_t>(memory);
  learn::RbfConfig rbf;
  rbf.low = low;
  rbf.high = high;
  rbf.centres_per_dim = r.per_dim("rbf_centers", 6, dims);
  rbf.width_factor = r.number("rbf_width_factor", 1.0);
  rbf.cutoff_sigmas = r.number("rbf_cutoff_sigmas", 3.0);
  rbf.normalize = r.boolean("rbf_normalize", false);

  learn::SarsaConfig c;
  c.alpha = r.number("alpha", c.alpha);
  c.gamma = r.number("gamma", c.gamma);
  c.lambda = r.number("lambda", c.lambda);
  c.trace = r.word("trace", "replacing", {"replacing", "accumulating"}) == "replacing" ? learn::TraceType::kReplacing
                                                                                       : learn::TraceType::kAccumulating;
  c.clear_other_actions = r.boolean("clear_other_actions", c.clear_other_actions);
  c.exploration = r.word("exploration", "epsilon_greedy", {"epsilon_greedy", "softmax"}) == "softmax"
                      ? learn::Exploration::kSoftmax
                      : learn::Exploration::kEpsilonGreedy;
  c.epsilon_start = r.number("epsilon_start", c.epsilon_start);
  c.epsilon_decay = r.number("epsilon_decay", c.epsilon_decay);
  c.epsilon_min = r.number("epsilon_min", c.epsilon_min);
  c.temperature_start = r.number("temperature_start", c.temperature_start);
  c.temperature_decay = r.number("temperature_decay", c.temperature_decay);
  c.temperature_min = r.number("temperature_min", c.temperature_min);
  c.initial_weight = r.number("initial_weight", c.initial_weight);
  c.trace_threshold = r.number("trace_threshold", c.trace_threshold);
  const long long max_traces = r.integer("max_traces", 0, 0, (1LL << 32) - 1);
  c.max_traces = static_cast<std::uint32_t>(max_traces);
  r.check_all_used();
  learn::validate(c);
  if (features == "tile") return {learn::FeatureCoder(learn::TileCoder(tiles)), transform, c};
  return {learn::FeatureCoder(learn::RbfFeatures(rbf)), transform, c};
}

}  // namespace splkeeper::bindings
