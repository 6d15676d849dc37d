// Conversion between Python dicts and the core's parameter structs.
//
// A config is a dict of sections ({"ball": {"rolling_deceleration_mm_s2": 300.0}, ...}). Every
// key is matched against the struct's visit_params list: an unknown section or key, a value of
// the wrong type, or a value out of range raises ValueError naming `section.key`.
#pragma once

#include <nanobind/nanobind.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>

#include "splkeeper/sim/params.hpp"
#include "splkeeper/sim/scene.hpp"

namespace splkeeper::bindings {

namespace nb = nanobind;

// Writes the keys of one section dict into a parameter struct.
struct DictReader {
  const char* section;
  nb::dict values;
  std::set<std::string>* used;

  template <class T>
  void operator()(const char* key, T& field, double low, double high, const char* /*doc*/) const {
    if (!values.contains(key)) return;
    used->insert(key);
    nb::handle value = values[key];
    const bool is_bool = nb::isinstance<nb::bool_>(value);
    if (!is_bool && !nb::isinstance<nb::int_>(value) && !nb::isinstance<nb::float_>(value))
      sim::fail(section, ".", key, " = ", repr(value), std::is_integral_v<T> ? " must be an integer" : " must be a number");
    if (is_bool && !std::is_integral_v<T>) sim::fail(section, ".", key, " = ", repr(value), " must be a number");
    // Range-checked as a double before any narrowing, so a huge value is named, not wrapped.
    double x = 0.0;
    try {
      x = nb::cast<double>(nb::float_(value));
    } catch (const nb::python_error&) {
      sim::fail(section, ".", key, " = ", repr(value), " is out of range [", low, ", ", high, "]");
    }
    if constexpr (std::is_integral_v<T>) {
      if (std::floor(x) != x) sim::fail(section, ".", key, " = ", repr(value), " must be an integer");
    }
    sim::check_range(section, key, x, low, high);
    field = static_cast<T>(x);
  }

  static std::string repr(nb::handle v) { return nb::cast<std::string>(nb::repr(v)); }
};

// Reads one section of `config` into `params`; unknown keys raise ValueError.
template <class Params>
void read_section(const nb::dict& config, const char* section, Params& params) {
  if (!config.contains(section)) return;
  nb::handle raw = config[section];
  if (!nb::isinstance<nb::dict>(raw)) sim::fail("config section '", section, "' must be a table/dict");
  nb::dict values = nb::borrow<nb::dict>(raw);
  std::set<std::string> used;
  visit_params(params, DictReader{section, values, &used});
  for (auto item : values) {
    const std::string key = nb::cast<std::string>(nb::str(item.first));
    if (!used.count(key)) {
      std::string known;
      visit_params(params, [&](const char* k, auto&, double, double, const char*) { known += known.empty() ? k : std::string(", ") + k; });
      sim::fail("unknown config key '", section, ".", key, "' (known keys of [", section, "]: ", known, ")");
    }
  }
}

// Refuses sections that no reader knows.
inline void check_sections(const nb::dict& config, std::initializer_list<const char*> known) {
  for (auto item : config) {
    const std::string name = nb::cast<std::string>(nb::str(item.first));
    bool ok = false;
    for (const char* k : known) ok = ok || name == k;
    if (!ok) {
      std::string list;
      for (const char* k : known) list += list.empty() ? k : std::string(", ") + k;
      sim::fail("unknown config section '", name, "' (known sections: ", list, ")");
    }
  }
}

// The scene part of a config dict.
inline sim::SceneConfig scene_config_from(const nb::dict& config) {
  sim::SceneConfig c;
  read_section(config, "field", c.field);
  read_section(config, "ball", c.ball);
  read_section(config, "keeper", c.keeper);
  read_section(config, "perception", c.perception);
  read_section(config, "ball_model", c.perception.model);
  read_section(config, "scene", c);
  sim::check_scene_config(c);
  return c;
}

// A parameter struct as a dict of its fields.
template <class Params>
nb::dict section_dict(Params params) {
  nb::dict d;
  visit_params(params, [&](const char* key, auto& value, double, double, const char*) { d[key] = value; });
  return d;
}

// (key, default, low, high, doc) rows of a parameter struct, for documentation and checks.
template <class Params>
nb::list section_schema(Params params) {
  nb::list rows;
  visit_params(params, [&](const char* key, auto& value, double low, double high, const char* doc) {
    rows.append(nb::make_tuple(key, value, low, high, doc));
  });
  return rows;
}

}  // namespace splkeeper::bindings
