// Pieces shared by the tasks that need a scene: how an episode ended and frame changes of the ball.
#pragma once

#include <cmath>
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

// The end of a step in which only a ball in the goal or out of the field ends the episode.
inline Outcome goal_or_out(std::uint32_t events) {
  if (events & sim::kEventBallInGoal) return Outcome::kGoal;
  return (events & sim::kEventBallOut) ? Outcome::kWide : Outcome::kNone;
}

// Whether the kicked ball, ignoring the keeper, crosses the goal line inside the mouth and is still
// rolling when it is wholly over the line (what the rules count as a goal), under the world's
// rolling (the truth, not the keeper's model); a kick that stops on the line is not on target.
inline bool kick_on_target(const sim::Scene& scene) {
  const sim::Field& field = scene.field();
  const sim::BallPhysics& world = scene.world_physics();
  const double over_x = field.goal_line_x() - 0.5 * field.params.line_width_mm - scene.config().ball.radius_mm;
  const sim::LineCrossing mouth = world.crossing_of_x_line(scene.ball(), field.goal_line_x());
  const sim::LineCrossing over = world.crossing_of_x_line(scene.ball(), over_x);
  return mouth.valid && over.valid && std::abs(mouth.offset_mm) < field.goal_radius();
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

// What every task keeps: its config, its scene, and the camera frames per decision (the config's
// decision_period_s in whole frames).
template <class Config>
class SceneTask {
 public:
  SceneTask(const sim::SceneConfig& scene_config, const Config& config)
      : config_(config), scene_(scene_config), frames_per_decision_(scene_.frames_for(config.decision_period_s)) {}

  const Config& config() const { return config_; }
  sim::Scene& scene() { return scene_; }
  const sim::Scene& scene() const { return scene_; }
  void seed(std::uint64_t seed, std::uint64_t stream) { scene_.seed(seed, stream); }
  int frames_per_decision() const { return frames_per_decision_; }

 protected:
  Config config_;
  sim::Scene scene_;
  int frames_per_decision_;
};

// The ball (position, velocity) in the keeper's robot frame.
inline sim::BallState to_robot_frame(const sim::BallState& b, const sim::RobotFrame& pose) {
  return {pose.to_local(b.position), pose.direction_to_local(b.velocity)};
}

}  // namespace splkeeper::tasks
