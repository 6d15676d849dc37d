// Pieces shared by the tasks that need a scene: how an episode ended and frame changes of the ball.
#pragma once

#include <cstdint>

#include "splkeeper/sim/ball.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/tasks/spec.hpp"

namespace splkeeper::tasks {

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
