// Pieces shared by the tasks: where observations come from and how an episode ended.
#pragma once

#include <cstdint>

#include "splkeeper/sim/ball.hpp"
#include "splkeeper/sim/scene.hpp"

namespace splkeeper::tasks {

// Which view of the ball the observation is built from.
enum class ObservationSource : int {
  kEstimate = 0,  // the keeper's Kalman-filtered ball model (default, as on the robot)
  kPercept = 1,   // the last raw percept (position only)
  kTrue = 2,      // the simulator's ground truth, no noise
};

inline const char* observation_source_name(ObservationSource s) {
  switch (s) {
    case ObservationSource::kEstimate: return "estimate";
    case ObservationSource::kPercept: return "percept";
    case ObservationSource::kTrue: return "true";
  }
  return "unknown";
}

// The true outcome of a shot, known once the ball is resolved.
enum class Outcome : int {
  kNone = 0,     // not resolved yet (episode running or cut by the time limit)
  kSaved = 1,    // the ball touched the keeper and did not end in the goal
  kGoal = 2,     // the ball ended wholly over the goal line inside the mouth
  kWide = 3,     // the ball left the field without touching the keeper
  kStopped = 4,  // the ball came to rest in the field without touching the keeper
};

// Outcome names, indexed by the Outcome code (the codes the batch envs and metrics report).
inline constexpr const char* kOutcomeNames[] = {"none", "saved", "goal", "wide", "stopped"};
inline constexpr int kOutcomeCount = static_cast<int>(sizeof(kOutcomeNames) / sizeof(kOutcomeNames[0]));

constexpr const char* outcome_name(Outcome o) { return kOutcomeNames[static_cast<int>(o)]; }

// Outcome implied by a step's events, or kNone while the ball is still in play.
inline Outcome outcome_from_events(std::uint32_t events, bool touched_keeper) {
  if (events & sim::kEventBallInGoal) return Outcome::kGoal;
  if (events & (sim::kEventBallOut | sim::kEventBallStopped))
    return touched_keeper ? Outcome::kSaved : ((events & sim::kEventBallOut) ? Outcome::kWide : Outcome::kStopped);
  return Outcome::kNone;
}

// Runs a scene forward without perception until the ball is resolved or the horizon passes.
// A ball that touched the keeper and is still rolling at the horizon counts as saved.
inline Outcome resolve_outcome(sim::Scene& scene, double horizon_s) {
  const double end_s = scene.time_s() + horizon_s;
  while (scene.time_s() < end_s) {
    const Outcome o = outcome_from_events(scene.advance_unobserved(end_s - scene.time_s()), scene.ball_touched_keeper());
    if (o != Outcome::kNone) return o;
  }
  return scene.ball_touched_keeper() ? Outcome::kSaved : Outcome::kStopped;
}

// The ball (position, velocity) in the keeper's robot frame.
inline sim::BallState to_robot_frame(const sim::BallState& b, const sim::RobotFrame& pose) {
  return {pose.to_local(b.position), pose.direction_to_local(b.velocity)};
}

}  // namespace splkeeper::tasks
