// Learner settings between Python and the core's declaration (learn/settings.hpp): a settings
// dict read into LearnerSettings, and the declaration exported for Python's SarsaSettings, CLI
// flags and docs. A key the declaration lacks, a wrong type or a value out of range raises
// ValueError naming the setting.
#pragma once

#include <nanobind/nanobind.h>

#include <cmath>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include "splkeeper/learn/features.hpp"
#include "splkeeper/learn/observation_transform.hpp"
#include "splkeeper/learn/sarsa_lambda.hpp"
#include "splkeeper/learn/settings.hpp"
#include "splkeeper/sim/params.hpp"

namespace splkeeper::bindings {

namespace nb = nanobind;

// Visitor of visit_settings that reads the dict's value of every declared setting it holds into
// the field, checking its type and range; None counts as absent (the default stays).
class SettingsReader {
 public:
  explicit SettingsReader(nb::dict settings) : settings_(std::move(settings)) {}

  // Numbers, integers, per-dimension integers, matrices and lists.
  template <class T>
  void operator()(const char* key, T& field, const learn::Range& range, const char* /*help*/) {
    if (!present(key)) return;
    nb::handle v = settings_[key];
    if constexpr (std::is_floating_point_v<T>) {
      field = checked_number(key, v, range);
    } else if constexpr (std::is_integral_v<T>) {
      field = static_cast<T>(checked_integer(key, v, range));
    } else if constexpr (std::is_same_v<T, learn::PerDimension>) {
      if (nb::isinstance<nb::int_>(v) && !nb::isinstance<nb::bool_>(v)) {
        field = {static_cast<int>(checked_integer(key, v, range)), {}};
      } else {
        field.each.clear();
        for (nb::handle x : sequence(key, v, "an integer or a list of integers"))
          field.each.push_back(static_cast<int>(checked_integer(key, x, range)));
      }
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      field.clear();
      for (nb::handle x : sequence(key, v, "a list of numbers")) field.push_back(checked_number(key, x, range));
    } else {
      field.clear();
      for (nb::handle row : sequence(key, v, "a list of rows")) {
        std::vector<double> values;
        for (nb::handle x : sequence(key, row, "a row: a list of numbers"))
          values.push_back(checked_number(key, x, range));
        field.push_back(std::move(values));
      }
    }
  }
  // Bools and words.
  template <class T>
  void operator()(const char* key, T& field, const char* /*help*/) {
    if (!present(key)) return;
    nb::handle v = settings_[key];
    if constexpr (std::is_same_v<T, bool>) {
      if (!nb::isinstance<nb::bool_>(v)) sim::fail("agent setting ", key, " = ", repr(v), " must be true or false");
      field = nb::cast<bool>(v);
    } else {
      if (!nb::isinstance<nb::str>(v)) sim::fail("agent setting ", key, " = ", repr(v), " must be a string");
      const std::string word = nb::cast<std::string>(v);
      for (std::size_t i = 0; i < std::size(learn::Words<T>::kNames); ++i) {
        if (word == learn::Words<T>::kNames[i]) {
          field = static_cast<T>(i);
          return;
        }
      }
      sim::fail("agent setting ", key, " = '", word, "' must be one of ", learn::words_of<T>());
    }
  }

  // Refuses keys nobody asked for.
  void check_all_used() const {
    for (auto item : settings_) {
      const std::string key = nb::cast<std::string>(nb::str(item.first));
      if (!used_.count(key)) sim::fail("unknown agent setting '", key, "'");
    }
  }

 private:
  // An integer within the (closed) range; a value beyond it is named, never narrowed.
  static long long checked_integer(const char* key, nb::handle v, const learn::Range& range) {
    if (nb::isinstance<nb::bool_>(v) || !nb::isinstance<nb::int_>(v))
      sim::fail("agent setting ", key, " = ", repr(v), " must be an integer");
    long long x = 0;
    try {
      x = nb::cast<long long>(v);
    } catch (const std::exception&) {
      sim::fail("agent setting ", key, " = ", repr(v), " is out of range ", range.text());
    }
    learn::check_setting(key, static_cast<double>(x), range);
    return x;
  }
  static double checked_number(const char* key, nb::handle v, const learn::Range& range) {
    if (nb::isinstance<nb::bool_>(v) || !(nb::isinstance<nb::int_>(v) || nb::isinstance<nb::float_>(v)))
      sim::fail("agent setting ", key, " = ", repr(v), " must be a number");
    double x = 0.0;
    try {
      x = nb::cast<double>(nb::float_(v));
    } catch (const nb::python_error&) {
      sim::fail("agent setting ", key, " = ", repr(v), " is beyond the range of a double");
    }
    if (!std::isfinite(x)) sim::fail("agent setting ", key, " = ", x, " must be finite");
    learn::check_setting(key, x, range);
    return x;
  }
  static nb::sequence sequence(const char* key, nb::handle v, const char* what) {
    if (!(nb::isinstance<nb::list>(v) || nb::isinstance<nb::tuple>(v)))
      sim::fail("agent setting ", key, " = ", repr(v), " must be ", what);
    return nb::borrow<nb::sequence>(v);
  }

  bool present(const char* key) {
    used_.insert(key);
    return settings_.contains(key) && !settings_[key].is_none();
  }
  static std::string repr(nb::handle v) { return nb::cast<std::string>(nb::repr(v)); }

  nb::dict settings_;
  std::set<std::string> used_;
};

// The settings of a dict, each read and range-checked; with `together`, also checked against
// each other (epsilon_min <= epsilon_start, ...).
inline learn::LearnerSettings read_learner_settings(nb::dict settings, bool together = true) {
  learn::LearnerSettings s;
  SettingsReader reader(std::move(settings));
  learn::visit_settings(s, reader);
  reader.check_all_used();
  if (together) learn::validate(s);
  return s;
}

// Visitor of visit_settings that exports each declaration as a dict: key, kind, default (the
// field's value in a default LearnerSettings), range (text, None for bools and words), choices
// (the words, None otherwise) and help.
struct SettingsExporter {
  nb::list out;

  template <class T>
  void operator()(const char* key, const T& field, const learn::Range& range, const char* help) {
    nb::object fallback = nb::none();
    const char* kind = "matrix";
    if constexpr (std::is_floating_point_v<T>) {
      kind = "number";
      fallback = nb::float_(field);
    } else if constexpr (std::is_integral_v<T>) {
      kind = "integer";
      fallback = nb::int_(field);
    } else if constexpr (std::is_same_v<T, learn::PerDimension>) {
      kind = "per_dimension";
      fallback = nb::int_(field.all);
    } else if constexpr (std::is_same_v<T, std::vector<double>>) {
      kind = "list";
    }
    add(key, kind, fallback, nb::str(range.text().c_str()), nb::none(), help);
  }
  template <class T>
  void operator()(const char* key, const T& field, const char* help) {
    if constexpr (std::is_same_v<T, bool>) {
      add(key, "bool", nb::bool_(field), nb::none(), nb::none(), help);
    } else {
      nb::list words;
      for (const char* word : learn::Words<T>::kNames) words.append(word);
      add(key, "word", nb::str(learn::Words<T>::kNames[static_cast<std::size_t>(field)]), nb::none(), words, help);
    }
  }
  void add(const char* key, const char* kind, nb::object fallback, nb::object range, nb::object choices,
           const char* help) {
    nb::dict d;
    d["key"] = key;
    d["kind"] = kind;
    d["default"] = fallback;
    d["range"] = range;
    d["choices"] = choices;
    d["help"] = help;
    out.append(d);
  }
};

// The declaration of every learner setting, in visit_settings' order (_core.learner_settings()).
inline nb::list learner_settings_declaration() {
  learn::LearnerSettings defaults;
  SettingsExporter exporter;
  learn::visit_settings(defaults, exporter);
  return exporter.out;
}

// The feature coder and learner configuration of a settings dict over observation bounds.
struct LearnerSetup {
  learn::FeatureCoder coder;
  learn::ObservationTransform transform;
  learn::SarsaConfig sarsa;
};

// Integers for each of `dims` dimensions; a list of another length is refused.
inline std::vector<int> per_dimension(const char* key, const learn::PerDimension& value, int dims) {
  if (!value.each.empty() && static_cast<int>(value.each.size()) != dims)
    sim::fail("agent setting ", key, " has ", value.each.size(), " entries; the observation has ", dims, " dimensions");
  return value.for_dims(dims);
}

inline LearnerSetup learner_setup_from(nb::dict settings, std::vector<double> low, std::vector<double> high) {
  learn::LearnerSettings s = read_learner_settings(std::move(settings));
  const int observation_dims = static_cast<int>(low.size());
  learn::ObservationTransform transform(observation_dims);
  const auto& matrix = s.transform;
  if (!matrix.empty()) {
    std::vector<double> flat;
    for (std::size_t i = 0; i < matrix.size(); ++i) {
      if (static_cast<int>(matrix[i].size()) != observation_dims)
        sim::fail("agent setting transform row ", i, " has ", matrix[i].size(), " entries; the observation has ",
                  observation_dims);
      flat.insert(flat.end(), matrix[i].begin(), matrix[i].end());
    }
    if (s.transform_low.size() != matrix.size() || s.transform_high.size() != matrix.size())
      sim::fail("agent settings transform_low and transform_high need ", matrix.size(),
                " bounds (one per transform row), got ", s.transform_low.size(), " and ", s.transform_high.size());
    transform = learn::ObservationTransform(flat, static_cast<int>(matrix.size()), observation_dims);
    low = s.transform_low;
    high = s.transform_high;
  } else if (!s.transform_low.empty() || !s.transform_high.empty()) {
    sim::fail("agent settings transform_low / transform_high need a transform");
  }
  const int dims = static_cast<int>(low.size());
  s.tiles.tiles_per_dim = per_dimension("tiles_per_dim", s.tiles_per_dim, dims);
  s.rbf.centres_per_dim = per_dimension("rbf_centers", s.rbf_centers, dims);
  s.tiles.low = s.rbf.low = low;
  s.tiles.high = s.rbf.high = high;
  if (s.features == learn::FeatureKind::kTile)
    return {learn::FeatureCoder(learn::TileCoder(s.tiles)), transform, s.sarsa};
  return {learn::FeatureCoder(learn::RbfFeatures(s.rbf)), transform, s.sarsa};
}

}  // namespace splkeeper::bindings
