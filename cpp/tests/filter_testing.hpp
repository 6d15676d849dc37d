// The nao preset's ball model (src/splkeeper/scenarios/nao.toml) for the perception tests: its
// own covariance and B-Human's start, with or without the competing hypotheses.
#pragma once

#include "splkeeper/sim/perception.hpp"

namespace splkeeper_tests {

inline splkeeper::sim::PerceptionParams nao_filter(int hypotheses) {
  splkeeper::sim::PerceptionParams p;
  p.model.assume_world_noise = 0;
  p.model.process_accel_sigma_mm_s2 = 0.0;
  p.model.process_position_sigma_mm = 0.1;
  p.model.process_velocity_sigma_mm_s = 1.0;
  p.model.start_from_two_percepts = 1;
  p.model.velocity_after_percepts = 4;
  p.model.stopped_below_mm_s = 80.0;
  p.model.hypotheses = hypotheses;
  return p;
}

}  // namespace splkeeper_tests
