// Hand-coded keepers for the joined task (tasks::KeeperTask), behind the agent interface of
// agents/agent.hpp.
//
//   RandomKeeper   a uniformly random action at every decision
//   CentreKeeper   walks to the middle of its goal line, faces the ball and stands; never dives
//   OracleKeeper   knows the shot in advance and picks, of a set of plans (walk to the shot's
//                  path or not; no motion or a motion at a delay after the kick), the one that
//                  plays out best: the upper bound of what the walk and the motions can save
//
// The random and centre keepers see what the robot sees (their ball estimate and pose); the
// oracle alone plays the episode's future out on copies of the task.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "splkeeper/agents/agent.hpp"
#include "splkeeper/agents/position_baselines.hpp"  // walk_command_towards, WalkControllerConfig
#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/rng.hpp"
#include "splkeeper/tasks/keeper.hpp"

namespace splkeeper::agents {

// For each walk axis, the task's command level nearest to the desired command (robot frame:
// mm/s, mm/s, rad/s). Ties go to the lower level.
inline void nearest_keeper_levels(const tasks::KeeperConfig& c, const sim::WalkVelocity& desired, int levels[3]) {
  const double want[3] = {desired.x, desired.y, desired.theta};
  for (int a = 0; a < 3; ++a) {
    double best = std::numeric_limits<double>::infinity();
    for (int i = 0; i < c.velocity_levels; ++i) {
      const int same[3] = {i, i, i};
      const sim::WalkVelocity v = tasks::keeper_command(c, same);
      const double got[3] = {v.x, v.y, v.theta};
      if (std::abs(got[a] - want[a]) < best) best = std::abs(got[a] - want[a]), levels[a] = i;
    }
  }
}

// Writes walk levels and a motion as the task's action: one joint index or four numbers.
inline void write_keeper_action(const tasks::KeeperTask& task, const int levels[3], int motion, std::int32_t* action) {
  if (!task.joint_action()) {
    for (int i = 0; i < 3; ++i) action[i] = levels[i];
    action[3] = motion;
    return;
  }
  const int n = task.config().velocity_levels;
  action[0] = ((levels[0] * n + levels[1]) * n + levels[2]) * tasks::kKeeperNumMotions + motion;
}

// The walk levels that lead the keeper to `target` (field frame) facing the seen ball.
inline void walk_levels_towards(const tasks::KeeperTask& task, sim::Vec2 target, int levels[3]) {
  const sim::Scene& scene = task.scene();
  const sim::RobotFrame& frame = scene.keeper().frame();
  const sim::Vec2 ball_local = frame.to_local(scene.perception().estimate().position);
  nearest_keeper_levels(task.config(), walk_command_towards(frame, target, ball_local, WalkControllerConfig{}), levels);
}

// A uniformly random action at every decision, from its own RNG.
class RandomKeeper : public HandCodedKeeper<RandomKeeper, tasks::KeeperTask> {
 public:
  void seed(std::uint64_t seed, std::uint64_t stream) { rng_.seed(seed, stream, sim::RngDomain::kAgent); }
  void act(const tasks::KeeperTask& task, const float* /*obs*/, std::int32_t* action) const {
    const auto n = static_cast<std::uint32_t>(task.config().velocity_levels);
    int levels[3];
    for (int& level : levels) level = static_cast<int>(rng_.uniform_int(n));
    write_keeper_action(task, levels, static_cast<int>(rng_.uniform_int(tasks::kKeeperNumMotions)), action);
  }

 private:
  mutable sim::Rng rng_;  // act() is const in the agent interface, yet a random policy draws
};

// The middle of the goal line with the standing keeper's feet on it, field frame.
inline sim::Vec2 goal_line_centre(const tasks::KeeperTask& task) {
  const sim::Footprint& feet = task.scene().keeper().motions().standing();
  return {task.scene().field().goal_line_x() + feet.forward_mm + feet.half_depth_mm, 0.0};
}

// Stands in the middle of its goal line facing the ball (walking there first); never dives.
class CentreKeeper : public HandCodedKeeper<CentreKeeper, tasks::KeeperTask> {
 public:
  void act(const tasks::KeeperTask& task, const float* /*obs*/, std::int32_t* action) const {
    int levels[3];
    walk_levels_towards(task, goal_line_centre(task), levels);
    write_keeper_action(task, levels, 0, action);
  }
};

// One of the oracle's plans: walk to the point of the shot's path nearest the keeper (or stay),
// and start `motion` (an index into kKeeperMotionNames, 0 none) `delay_s` after the kick.
struct KeeperPlan {
  bool walk = false;
  int motion = 0;
  double delay_s = 0.0;
};

// The plans the oracle tries, in the order it prefers them at equal reward: no dive before a
// dive, staying before walking, an early dive before a late one.
inline std::vector<KeeperPlan> oracle_plans() {
  std::vector<KeeperPlan> plans;
  for (const bool walk : {false, true}) plans.push_back({walk, 0, 0.0});
  for (const bool walk : {false, true})
    for (int motion = 1; motion < tasks::kKeeperNumMotions; ++motion)
      for (int k = 0; k <= 8; ++k) plans.push_back({walk, motion, 0.1 * k});
  return plans;
}

class OracleKeeper {
 public:
  static constexpr bool kLearns = false;

  void seed(std::uint64_t /*seed*/, std::uint64_t /*stream*/) {}

  // Plans the episode, then follows the plan.
  void start(const tasks::KeeperTask& task, const float* /*obs*/, std::int32_t* action) {
    plan_episode(task);
    follow(task, plan_, spot_, action);
  }
  void step(const tasks::KeeperTask& task, double /*reward*/, const float* /*obs*/, std::int32_t* action) {
    follow(task, plan_, spot_, action);
  }
  void end(const tasks::KeeperTask&, double, bool, const float*) {}
  // Evaluation: as start at an episode's first decision (time zero), as step after it.
  void act(const tasks::KeeperTask& task, const float* /*obs*/, std::int32_t* action) const {
    if (task.scene().time_s() == 0.0) plan_episode(task);
    follow(task, plan_, spot_, action);
  }

  const KeeperPlan& plan() const { return plan_; }

  // Where the kicked ball's straight path (ignoring the keeper) comes nearest the keeper's
  // start, field frame: the ball at the kick is found by playing the wait out on a copy.
  static sim::Vec2 shot_path_spot(const tasks::KeeperTask& task) {
    tasks::KeeperTask probe = task;
    float obs[tasks::kKeeperObservationSize];
    bool terminated = false;
    const int still[3] = {task.config().velocity_levels / 2, task.config().velocity_levels / 2,
                          task.config().velocity_levels / 2};
    std::int32_t action[tasks::kKeeperAxes];
    for (int i = 0; i < 100000 && !probe.kicked() && !terminated; ++i) {
      write_keeper_action(probe, still, 0, action);
      probe.step(action, obs, &terminated);
    }
    const sim::BallState& ball = probe.scene().ball();
    const sim::Vec2 keeper = task.scene().keeper().pose().position;
    const double speed = ball.velocity.norm();
    if (speed == 0.0) return keeper;
    const sim::Vec2 end = probe.scene().physics().stop_point(ball);
    sim::Vec2 spot = sim::closest_point_on_segment(keeper, ball.position, end);
    // In front of the goal line: a keeper behind it would stand in the goal.
    spot.x = std::max(spot.x, goal_line_centre(task).x);
    return spot;
  }

 private:
  // The plan's action now: walk (or stand) and, once its time after the kick has come, the motion.
  static void follow(const tasks::KeeperTask& task, const KeeperPlan& plan, sim::Vec2 spot, std::int32_t* action) {
    int levels[3];
    const int still = task.config().velocity_levels / 2;
    if (plan.walk) {
      walk_levels_towards(task, spot, levels);
    } else {
      for (int& level : levels) level = still;
    }
    const bool due = task.kicked() && task.scene().time_s() + 1e-9 >= task.shot().kick_time_s + plan.delay_s;
    write_keeper_action(task, levels, due ? plan.motion : 0, action);
  }

  // Every plan played out on a copy of the task; the best is kept.
  void plan_episode(const tasks::KeeperTask& task) const {
    spot_ = shot_path_spot(task);
    double best = -std::numeric_limits<double>::infinity();
    for (const KeeperPlan& plan : oracle_plans()) {
      const double reward = play_out(task, plan, spot_);
      if (reward > best) best = reward, plan_ = plan;
    }
  }

  // The return of the episode's rest under `plan`, on a copy.
  static double play_out(const tasks::KeeperTask& task, const KeeperPlan& plan, sim::Vec2 spot) {
    tasks::KeeperTask copy = task;
    float obs[tasks::kKeeperObservationSize];
    std::int32_t action[tasks::kKeeperAxes];
    bool terminated = false;
    double total = 0.0;
    const int limit = task.spec().max_episode_steps;
    for (int i = 0; i < limit && !terminated; ++i) {
      follow(copy, plan, spot, action);
      total += copy.step(action, obs, &terminated);
    }
    return total;
  }

  // Mutable because act() is const in the agent interface, yet it plans at an episode's start.
  mutable KeeperPlan plan_;
  mutable sim::Vec2 spot_{};
};

}  // namespace splkeeper::agents
