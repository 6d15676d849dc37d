// Hand-coded keepers for the catching task (tasks::CatchTask): the floor and ceiling a learned
// keeper is measured against.
//
// Every agent here implements the compile-time interface of agents/agent.hpp and decides from
// what the robot knows: its own Kalman ball estimate (field frame, turned into the robot frame
// with the keeper's pose), its pose, the field and the ball's rolling model. None reads the true
// ball (scene().ball()) or the observation source the task was configured with.
//
//   AlwaysStand      never blocks (the "do nothing" floor)
//   AlwaysBlock      blocks at the first decision
//   RandomCatch      blocks with a fixed probability per decision
//   ModelBasedCatch  the paper's catching possibility applied to the ball estimate
//   BHumanCatch      B-Human's catch trigger and choice of method, without jump or side step
#pragma once

#include <cmath>
#include <cstdint>

#include "splkeeper/agents/agent.hpp"
#include "splkeeper/sim/ball.hpp"
#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/params.hpp"
#include "splkeeper/sim/rng.hpp"
#include "splkeeper/tasks/catch.hpp"
#include "splkeeper/tasks/common.hpp"

namespace splkeeper::agents {

// The keeper's own ball estimate (Kalman model) in its robot frame: position mm, velocity mm/s.
// Shared by every hand-coded keeper; Task is any task with a scene() (Catch or Position).
template <class Task>
sim::BallState estimated_ball_in_robot_frame(const Task& task) {
  const sim::Scene& scene = task.scene();
  return tasks::to_robot_frame(scene.perception().estimate(), scene.keeper().frame());
}

// Never blocks: what the keeper's standing feet stop on their own.
class AlwaysStand : public HandCodedKeeper<AlwaysStand, tasks::CatchTask> {
 public:
  // Writes the stand action.
  void act(const tasks::CatchTask& /*task*/, const float* /*obs*/, std::int32_t* action) const {
    action[0] = tasks::kActionStand;
  }
};

// Blocks at once: the episode ends at the first decision with the legs spreading.
class AlwaysBlock : public HandCodedKeeper<AlwaysBlock, tasks::CatchTask> {
 public:
  // Writes the block action.
  void act(const tasks::CatchTask& /*task*/, const float* /*obs*/, std::int32_t* action) const {
    action[0] = tasks::kActionBlock;
  }
};

// Parameters of RandomCatch.
struct RandomCatchConfig {
  double block_probability = 0.5;  // chance of blocking at each decision, in [0, 1]
};

template <class V>
void visit_params(RandomCatchConfig& p, V&& v) {
  v("block_probability", p.block_probability, 0.0, 1.0, "chance of blocking at each decision");
}

// Blocks with a fixed probability at every decision, from its own RNG (a seed replays it).
class RandomCatch : public HandCodedKeeper<RandomCatch, tasks::CatchTask> {
 public:
  // Refuses an out-of-range probability.
  explicit RandomCatch(const RandomCatchConfig& config = {}) : config_(config) {
    sim::check_params("random_catch", config_);
  }

  const RandomCatchConfig& config() const { return config_; }

  // Re-seeds the agent's RNG from a seed and a stream index.
  void seed(std::uint64_t seed, std::uint64_t stream) { rng_.seed(seed, stream, sim::RngDomain::kAgent); }
  // A random decision; draws from the RNG, so evaluation with act() is random too.
  void act(const tasks::CatchTask& /*task*/, const float* /*obs*/, std::int32_t* action) const {
    action[0] = rng_.uniform() < config_.block_probability ? tasks::kActionBlock : tasks::kActionStand;
  }

 private:
  RandomCatchConfig config_;
  // Mutable because act() is const in the agent interface yet a random policy must draw.
  mutable sim::Rng rng_;
};

// Blocks exactly when the paper's catching possibility holds for the keeper's ball estimate:
// the estimated ball rolls towards the keeper and crosses its y-axis, before stopping, within
// the task's catching_threshold_mm. With exact perception this agrees with the paper's reward
// at every decision but those where the estimate has not yet seen the ball move.
class ModelBasedCatch : public HandCodedKeeper<ModelBasedCatch, tasks::CatchTask> {
 public:
  // Blocks when the catching possibility of the estimate holds.
  void act(const tasks::CatchTask& task, const float* /*obs*/, std::int32_t* action) const {
    action[0] = catching_possible(task) ? tasks::kActionBlock : tasks::kActionStand;
  }

  // The paper's catching possibility computed from the keeper's ball estimate.
  static bool catching_possible(const tasks::CatchTask& task) {
    return tasks::catching_possibility(task.scene().physics(), estimated_ball_in_robot_frame(task),
                                       task.config().catching_threshold_mm);
  }
};

// Thresholds of B-Human's catch trigger (B-Human code release, keeper behaviour). The block's
// reach is not a parameter here: it is the keeper's own genuflect (its motion table).
struct BHumanCatchConfig {
  // The shot counts as going towards the own goal when the segment from the estimated ball to
  // where 1 s of its current velocity takes it crosses the goal mouth. Velocity times this
  // horizon, not the rolling model: B-Human's test ignores the deceleration.
  double goal_segment_horizon_s = 1.0;
  // Predicted time for the ball to reach the keeper's y-axis (robot frame, rolling model):
  // below the minimum no motion would arrive in time, above the maximum the shot is too early
  // to commit to.
  double min_time_to_keeper_s = 0.3;
  double max_time_to_keeper_s = 3.0;
  // Farther balls are not trusted enough to commit to a motion, mm (robot frame distance).
  double max_ball_distance_mm = 3000.0;
  // |lateral crossing point| up to which the standing feet stop the ball: keep standing, mm.
  double stand_max_offset_mm = 60.0;
};

template <class V>
void visit_params(BHumanCatchConfig& p, V&& v) {
  v("goal_segment_horizon_s", p.goal_segment_horizon_s, 0.0, 10.0,
    "seconds of ball velocity whose segment must cross the goal mouth, s");
  v("min_time_to_keeper_s", p.min_time_to_keeper_s, 0.0, 10.0, "earliest predicted arrival at the keeper's y-axis, s");
  v("max_time_to_keeper_s", p.max_time_to_keeper_s, 0.0, 60.0, "latest predicted arrival at the keeper's y-axis, s");
  v("max_ball_distance_mm", p.max_ball_distance_mm, 0.0, 20000.0, "farthest ball the keeper reacts to, mm");
  v("stand_max_offset_mm", p.stand_max_offset_mm, 0.0, 2000.0, "|crossing y| the standing feet cover, mm");
}

// What BHumanCatch concluded from the ball estimate at one decision (for tests and plots).
struct BHumanCatchDecision {
  bool towards_goal = false;      // the 1 s velocity segment crosses the goal mouth (field frame)
  bool crossing_valid = false;    // the rolling ball reaches the keeper's y-axis before stopping
  double time_to_keeper_s = 0.0;  // predicted time to the keeper's y-axis, s
  double crossing_y_mm = 0.0;     // lateral crossing point, robot frame, mm (left positive)
  double ball_distance_mm = 0.0;  // distance of the estimated ball from the keeper, mm
  bool triggered = false;         // all conditions of the trigger hold
  bool block = false;             // the chosen method is the block (spread legs)
};

// B-Human's keeper catch rule restricted to this task's motions. The trigger fires when the
// estimated ball rolls towards the own goal, reaches the keeper's y-axis in 0.3-3 s and is
// closer than 3 m; the method is then chosen by the lateral crossing point y: stand for
// |y| <= 60 mm (the feet stop it), block (B-Human's "genuflect", spread legs) for |y| up to the
// block's half-width, and otherwise stand, because this keeper can neither jump nor side-step.
// B-Human's "ball seen in the last 100 ms" condition always holds here: the simulated camera
// sees the ball every frame.
class BHumanCatch : public HandCodedKeeper<BHumanCatch, tasks::CatchTask> {
 public:
  // Refuses out-of-range thresholds.
  explicit BHumanCatch(const BHumanCatchConfig& config = {}) : config_(config) {
    sim::check_params("bhuman_catch", config_);
    if (config_.max_time_to_keeper_s < config_.min_time_to_keeper_s)
      sim::fail("bhuman_catch.max_time_to_keeper_s = ", config_.max_time_to_keeper_s,
                " is below bhuman_catch.min_time_to_keeper_s = ", config_.min_time_to_keeper_s);
  }

  const BHumanCatchConfig& config() const { return config_; }

  // Blocks when the trigger fires and the crossing lies in the block's reach beyond the feet.
  void act(const tasks::CatchTask& task, const float* /*obs*/, std::int32_t* action) const {
    action[0] = decide(task).block ? tasks::kActionBlock : tasks::kActionStand;
  }

  // Evaluates the trigger and the method on the keeper's current ball estimate.
  BHumanCatchDecision decide(const tasks::CatchTask& task) const {
    const sim::Scene& scene = task.scene();
    const sim::BallState& field_ball = scene.perception().estimate();
    BHumanCatchDecision d;
    d.towards_goal = crosses_goal_mouth(scene.field(), field_ball);
    const sim::BallState local = estimated_ball_in_robot_frame(task);
    d.ball_distance_mm = local.position.norm();
    const sim::LineCrossing c = scene.physics().crossing_of_x_line(local, 0.0);
    d.crossing_valid = c.valid;
    d.time_to_keeper_s = c.time_s;
    d.crossing_y_mm = c.offset_mm;
    d.triggered = d.towards_goal && c.valid && c.time_s >= config_.min_time_to_keeper_s &&
                  c.time_s <= config_.max_time_to_keeper_s && d.ball_distance_mm < config_.max_ball_distance_mm;
    const sim::Footprint& block = scene.keeper().motions().bounds(sim::kMotionGenuflect);
    d.block = d.triggered && std::abs(c.offset_mm) > config_.stand_max_offset_mm &&
              std::abs(c.offset_mm - block.lateral_mm) <= block.half_width_mm;
    return d;
  }

  // Whether the segment from the ball to ball + horizon * velocity (field frame) crosses the own
  // goal line between the post centres.
  bool crosses_goal_mouth(const sim::Field& field, const sim::BallState& ball) const {
    const double line_x = field.goal_line_x();
    const sim::Vec2 end = ball.position + ball.velocity * config_.goal_segment_horizon_s;
    if (!(ball.velocity.x < 0.0 && ball.position.x >= line_x && end.x <= line_x)) return false;
    const double y = ball.position.y + ball.velocity.y * ((line_x - ball.position.x) / ball.velocity.x);
    return std::abs(y) <= field.post_y();
  }

 private:
  BHumanCatchConfig config_;
};

}  // namespace splkeeper::agents
