// The catching task's spec and observation (paper, Table I), apart from the task so that the
// robot-side runtime (deploy/) builds its observation with the same function as training, from
// std-only headers.
#pragma once

#include <algorithm>
#include <cmath>
#include <iterator>
#include <type_traits>

#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/perception.hpp"
#include "splkeeper/tasks/spec.hpp"

namespace splkeeper::tasks {

// The spec. Observation (Table I): the ball now and one camera frame before, robot frame.
inline constexpr int kCatchObservationSize = 4;
inline constexpr const char* kCatchObservationNames[kCatchObservationSize] = {"x0", "x-1", "abs(y0)", "abs(y-1)"};
inline constexpr const char* kCatchObservationUnits[kCatchObservationSize] = {"mm", "mm", "mm", "mm"};
inline constexpr float kCatchObservationLow[kCatchObservationSize] = {0.f, 0.f, 0.f, 0.f};
inline constexpr float kCatchObservationHigh[kCatchObservationSize] = {2750.f, 2750.f, 1500.f, 1500.f};
// Actions: one decision per camera frame, an index into kCatchActionNames.
inline constexpr int kActionStand = 0;
inline constexpr int kActionBlock = 1;
inline constexpr const char* kCatchActionNames[] = {"stand", "block"};
inline constexpr int kCatchNumActions = static_cast<int>(std::size(kCatchActionNames));
inline constexpr Outcome kCatchOutcomes[] = {Outcome::kSaved, Outcome::kGoal, Outcome::kWide, Outcome::kStopped};

inline TaskSpec catch_spec() {
  ActionSpec action;
  action.sizes[0] = kCatchNumActions;
  action.names[0] = "decision";
  action.choices = kCatchActionNames;
  const ObservationSpec observation{kCatchObservationSize, kCatchObservationNames, kCatchObservationUnits,
                                    kCatchObservationLow, kCatchObservationHigh};
  // 300 decisions: 10 s at the paper's 30 Hz camera, longer than any kick takes to resolve.
  return {"catch", observation, action, kCatchOutcomes, static_cast<int>(std::size(kCatchOutcomes)), 300};
}

// The catching observation (x0, x-1, |y0|, |y-1|) in the keeper's frame `pose`, clipped to
// Table I, from the view of the ball that the observation source names in perception state `p`
// (field frame, mm). `kSource` is an ObservationSource; for the ball model, `kPrevious` chooses
// the previous position as the estimate rolled back one frame of `frame_s` (0, a fixed-lag
// smoothed position: its difference to the estimate is the filter's velocity rather than the
// filter's noise, which at 1-2 m is as large as a frame's ball motion) or the previous filtered
// estimate (1). Without branches, for SIMD lanes; the choice is a template argument since lanes
// do not vectorise a select on it.
template <int kSource, int kPrevious>
SPLKEEPER_LANE_INLINE void catch_observation(double deceleration, double frame_s, const sim::RobotFrame& pose,
                                             const sim::PerceptionState& p, float* obs) {
  const sim::BallModelState& m = p.model;
  sim::Vec2 now = p.memory.last_true, before = p.memory.previous_true;
  if constexpr (kSource == static_cast<int>(ObservationSource::kEstimate)) {
    now = {m.x, m.y};
    if constexpr (kPrevious == 0) sim::rolled_back(deceleration, frame_s, m.x, m.y, m.vx, m.vy, before.x, before.y);
    else before = p.memory.previous_estimate.position;
  } else if constexpr (kSource == static_cast<int>(ObservationSource::kPercept)) {
    now = p.memory.last_percept;
    before = p.memory.previous_percept;
  }
  const sim::Vec2 now_local = pose.to_local(now), before_local = pose.to_local(before);
  const double values[kCatchObservationSize] = {now_local.x, before_local.x, std::abs(now_local.y),
                                                std::abs(before_local.y)};
  for (int k = 0; k < kCatchObservationSize; ++k)
    obs[k] = std::clamp(static_cast<float>(values[k]), kCatchObservationLow[k], kCatchObservationHigh[k]);
}

// Calls f(source, previous) with the observation choice of a config (ObservationSource,
// previous position) as std::integral_constant arguments: one instantiation per choice.
template <class F>
void with_observation_choice(int source, int previous, F&& f) {
  with_observation_source(source, [&](auto s) {
    constexpr bool kEstimate = decltype(s)::value == static_cast<int>(ObservationSource::kEstimate);
    if (kEstimate && previous != 0) f(s, std::integral_constant<int, kEstimate ? 1 : 0>{});
    else f(s, std::integral_constant<int, 0>{});
  });
}

}  // namespace splkeeper::tasks
