// Named, range-checked parameters.
//
// Every parameter struct of the core has a `visit_params(struct, visitor)` overload that lists
// its fields with their names and valid ranges. The bindings use it to read and write configs
// by key (so a config file with an unknown key is refused with its name) and
// `check_params` uses it to refuse out-of-range values before anything runs.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace splkeeper::sim {

// Throws std::invalid_argument with a message built from the arguments.
template <class... Args>
[[noreturn]] void fail(const Args&... parts) {
  std::ostringstream msg;
  (msg << ... << parts);
  throw std::invalid_argument(msg.str());
}

// Throws std::invalid_argument naming `section.key` when value lies outside [low, high].
template <class T>
void check_range(const char* section, const char* key, T value, double low, double high) {
  const double v = static_cast<double>(value);
  if (!(std::isfinite(v) && v >= low && v <= high))
    fail(section, ".", key, " = ", v, " is out of range [", low, ", ", high, "]");
}

// Range-checks every field of `params` (a struct with a visit_params overload).
template <class Params>
void check_params(const char* section, Params& params) {
  visit_params(params, [section](const char* key, auto& value, double low, double high, const char* /*doc*/) {
    check_range(section, key, value, low, high);
  });
}

// Refuses a `section` whose low and high keys are out of order, e.g. vx_max_mm_s below vx_min_mm_s.
struct OrderedKeys {
  const char* section;
  void operator()(const char* low_key, double low, const char* high_key, double high) const {
    if (high < low) fail(section, ".", high_key, " = ", high, " is below ", section, ".", low_key, " = ", low);
  }
};

}  // namespace splkeeper::sim
