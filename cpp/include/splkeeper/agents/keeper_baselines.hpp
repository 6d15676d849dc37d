// Hand-coded keepers for the joined task (tasks::KeeperTask), behind the agent interface of
// agents/agent.hpp.
//
//   RandomKeeper      a uniformly random action at every decision
//   CentreKeeper      walks to the middle of its goal line, faces the ball and stands; never dives
//   BHumanKeeper      B-Human's goalkeeper: its position, catch trigger and InterceptBall's
//                     stand / walk / jump choice
//   PaperFusedKeeper  the paper's learned positioning and catching, switched by B-Human's trigger
//   OracleKeeper      knows the shot in advance and picks, of a set of plans (walk to the shot's
//                     path or not; no motion or a motion at a delay after the kick), the one that
//                     plays out best: the upper bound of what the walk and the motions can save
//
// All but the oracle see what the robot sees (their ball estimate and pose); the oracle alone
// plays the episode's future out on copies of the task.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <iterator>
#include <limits>
#include <type_traits>
#include <utility>
#include <vector>

#include "splkeeper/agents/agent.hpp"
#include "splkeeper/agents/catch_baselines.hpp"     // bhuman_catch_step, BHumanCatchConfig
#include "splkeeper/agents/position_baselines.hpp"  // bhuman_keeper_position, walk_command_towards
#include "splkeeper/agents/sarsa_agent.hpp"
#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/rng.hpp"
#include "splkeeper/tasks/catch.hpp"
#include "splkeeper/tasks/catch_observation.hpp"
#include "splkeeper/tasks/keeper.hpp"
#include "splkeeper/tasks/position.hpp"

namespace splkeeper::agents {

// For each walk axis, the task's command level nearest to the desired command (robot frame:
// mm/s, mm/s, rad/s). Ties go to the lower level.
inline void nearest_keeper_levels(const tasks::KeeperConfig& c, const sim::WalkVelocity& desired, int levels[3]) {
  nearest_walk_levels(c.velocity_levels, [&](const int* l) { return tasks::position_command(c, l); }, desired, levels);
}

// Writes walk levels and a motion as the task's action: one joint index or four numbers.
inline void write_keeper_action(const tasks::KeeperTask& task, const int levels[3], int motion, std::int32_t* action) {
  write_levels(levels, 3, task.config().velocity_levels, task.joint_action(), action);
  if (task.joint_action()) action[0] = action[0] * tasks::kKeeperNumMotions + motion;
  else action[3] = motion;
}

// The walk levels that lead the keeper to `target` (field frame) facing the seen ball.
inline void walk_levels_towards(const tasks::KeeperTask& task, sim::Vec2 target, int levels[3],
                                const WalkControllerConfig& gains = {}) {
  const sim::Scene& scene = task.scene();
  const sim::RobotFrame& frame = scene.keeper().frame();
  const sim::Vec2 ball_local = frame.to_local(scene.perception().estimate().position);
  nearest_keeper_levels(task.config(), walk_command_towards(frame, target, ball_local, gains), levels);
}

// The walk levels nearest to standing still (with 5 levels of the nao ranges, vx's nearest is
// 40 mm/s: the range -150..230 mm/s has no zero level).
inline void stand_levels(const tasks::KeeperTask& task, int levels[3]) {
  nearest_keeper_levels(task.config(), sim::WalkVelocity{}, levels);
}

// A uniformly random action at every decision, from its own RNG.
class RandomKeeper : public RandomHandCodedKeeper<RandomKeeper, tasks::KeeperTask> {
 public:
  void act(const tasks::KeeperTask& task, const float* /*obs*/, std::int32_t* action) const {
    const auto n = static_cast<std::uint32_t>(task.config().velocity_levels);
    int levels[3];
    for (int& level : levels) level = static_cast<int>(rng_.uniform_int(n));
    write_keeper_action(task, levels, static_cast<int>(rng_.uniform_int(tasks::kKeeperNumMotions)), action);
  }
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

// The task's motion (an index into kKeeperMotionNames) of an InterceptBall method: none for stand
// and walk, then genuflect, jump left and jump right.
inline int keeper_motion_of(Interception m) {
  constexpr int kMotion[] = {0, 0, 1, 2, 3};
  static_assert(std::size(kMotion) == static_cast<std::size_t>(Interception::kJumpRight) + 1, "one per method");
  return kMotion[static_cast<int>(m)];
}

// B-Human's goalkeeper (Code Release 2025: Goalkeeper.cpp, HandleGoalkeeperCatchBall.cpp,
// InterceptBall.cpp) on the joined task. Until the catch trigger fires it walks to
// bhuman_keeper_position of its ball estimate facing the ball (BHumanPosition's controller);
// after the trigger it stands for the 100 ms wait, then each decision InterceptBall chooses among
// stand, walk sideways to the crossing and the jump to the crossing's side (never the genuflect:
// DOMAIN.md). A jump is requested only after the kick (the task's kicked flag): B-Human's trigger
// needs a rolling ball, and in open play a ball rolling slowly before the kick may trigger it.
class BHumanKeeper : public HandCodedKeeper<BHumanKeeper, tasks::KeeperTask> {
 public:
  // InterceptBall's methods offered to the goalkeeper.
  static constexpr unsigned kKeeperMethods = bit(Interception::kStand) | bit(Interception::kWalk) |
                                             bit(Interception::kJumpLeft) | bit(Interception::kJumpRight);

  // Refuses out-of-range or contradicting parameters.
  explicit BHumanKeeper(const BHumanPositionConfig& position = {}, const BHumanCatchConfig& catching = {})
      : position_(position), catching_(catching) {
    check_bhuman_position_config(position_);
    check_bhuman_catch_config(catching_);
  }

  const BHumanPositionConfig& position_config() const { return position_; }

  // Advances the catch behaviour by one decision and writes its walk and motion.
  void act(const tasks::KeeperTask& task, const float* /*obs*/, std::int32_t* action) const {
    const sim::Scene& scene = task.scene();
    last_ = bhuman_catch_step(catching_, scene, kKeeperMethods, state_);
    int levels[3];
    int motion = 0;
    if (!triggered()) {
      walk_levels_towards(task, bhuman_keeper_position(position_, scene.field(), scene.perception().estimate().position),
                          levels, position_.walk);
    } else if (last_.method == Interception::kWalk) {
      // Sideways onto the crossing: the point of the keeper's y-axis the ball is predicted to pass.
      walk_levels_towards(task, scene.keeper().frame().to_field({0.0, last_.decision.crossing_y_mm}), levels,
                          position_.walk);
    } else {
      stand_levels(task, levels);
      if (task.kicked()) motion = keeper_motion_of(last_.method);
    }
    write_keeper_action(task, levels, motion, action);
  }

  // The trigger has fired and not let go (preparingCatch or doingCatch) after the last decision.
  bool triggered() const { return state_.preparing_since_s >= 0.0; }
  // Past the wait (doingCatch) after the last decision.
  bool catching() const { return state_.catching; }
  // The last decision's method and the trigger's tests.
  const BHumanCatchChoice& last_choice() const { return last_; }

 private:
  BHumanPositionConfig position_;
  BHumanCatchConfig catching_;
  mutable BHumanCatchState state_;
  mutable BHumanCatchChoice last_;
};

// The paper's two learned behaviours fused by B-Human's trigger: until the trigger (with its
// 100 ms wait, as BHumanKeeper) the learned positioner walks, greedy every Position decision
// period (0.2 s in the paper) on the Keeper observation's first five values (exactly the Position
// task's observation: tasks::position_observation_values of the same seen ball, clipped to
// Table II), its command mapped to the Keeper task's nearest levels (the two tasks' level ranges
// may differ); during the wait the keeper stands; from then on the learned catcher decides each
// decision on the Catch task's observation, built by the same tasks::catch_observation from this
// scene's perception, and the keeper genuflects (after the kick) when it says block: the paper's
// catcher knows only stand and block.
//
// The catcher's observation is built as the Catch task builds it; what differs is the situation
// it is asked in: the keeper may still be walking (the walking percept noise), stands where the
// positioner put it rather than in the Catch task's start spread, sees this task's shots (penalty
// 1300 mm, open play 400-2000 mm from the goal centre, 980-1643 mm/s with kick noise) instead of
// the Catch task's (800-2250 mm ahead, 500-1800 mm/s), is first asked after the trigger's wait
// instead of 3 frames after the kick, and is asked again after a block (the Catch task ends there).
//
// PositionAgent is SarsaAgent (a joint index over the Position task's levels) or
// DecentralizedSarsaAgent (one level per axis); the catcher is a SarsaAgent on the Catch task.
template <class PositionAgent>
class PaperFusedKeeper : public HandCodedKeeper<PaperFusedKeeper<PositionAgent>, tasks::KeeperTask> {
 public:
  static_assert(std::is_same_v<PositionAgent, SarsaAgent> || std::is_same_v<PositionAgent, DecentralizedSarsaAgent>,
                "the positioner is a SARSA(lambda) agent of the Position task");
  static constexpr bool kJointPositionAction = std::is_same_v<PositionAgent, SarsaAgent>;

  // The agents with their weights set, and the task configs they were trained on: the positioner's
  // levels and the catcher's observation choice (observation_source, previous_position) come from them.
  PaperFusedKeeper(PositionAgent positioner, const tasks::PositionConfig& position_config, SarsaAgent catcher,
                   const tasks::CatchConfig& catch_config, const BHumanCatchConfig& trigger = {})
      : positioner_(std::move(positioner)),
        position_config_(position_config),
        catcher_(std::move(catcher)),
        catch_config_(catch_config),
        trigger_(trigger) {
    tasks::check_position_config(position_config_);
    tasks::check_catch_config(catch_config_);
    check_bhuman_catch_config(trigger_);
  }

  // Advances the trigger by one decision and writes the positioner's walk or the catcher's motion.
  void act(const tasks::KeeperTask& task, const float* obs, std::int32_t* action) const {
    const sim::Scene& scene = task.scene();
    const double now = scene.time_s();
    if (now <= state_.last_time_s) position_time_s_ = -1.0;  // a new episode (as bhuman_catch_step sees it)
    bhuman_catch_step(trigger_, scene, BHumanCatch::kCatchMethods, state_);
    int levels[3];
    int motion = 0;
    blocks_ = positioner_decided_ = false;
    if (!triggered()) {
      // The positioner decides once per Position decision period, as it was trained, and its walk
      // is held in between (1e-9: whole camera frames whose sum may round below the period).
      if (position_time_s_ < 0.0 || now - position_time_s_ >= position_config_.decision_period_s - 1e-9) {
        position_levels(task, obs, held_levels_);
        position_time_s_ = now;
        positioner_decided_ = true;
      }
      std::copy(held_levels_, held_levels_ + 3, levels);
    } else {
      position_time_s_ = -1.0;  // after the trigger lets go the positioner decides afresh
      stand_levels(task, levels);
      if (state_.catching) {
        float catch_obs[tasks::kCatchObservationSize];
        catch_observation(scene, catch_obs);
        std::int32_t decision[1];
        catcher_.act(task, catch_obs, decision);
        blocks_ = decision[0] == tasks::kActionBlock;
        if (blocks_ && task.kicked()) motion = keeper_motion_of(Interception::kGenuflect);
      }
    }
    write_keeper_action(task, levels, motion, action);
  }

  // The Catch task's observation (x0, x-1, |y0|, |y-1|) of `scene`, as the catcher was trained on.
  void catch_observation(const sim::Scene& scene, float* out) const {
    tasks::with_observation_choice(catch_config_.observation_source, catch_config_.previous_position,
                                   [&](auto source, auto previous) {
                                     tasks::catch_observation<decltype(source)::value, decltype(previous)::value>(
                                         scene.physics().deceleration(), scene.perception().frame_period_s(),
                                         scene.keeper().frame(), scene.perception().state(), out);
                                   });
  }

  // The positioner's greedy walk as the Keeper task's levels, from the observation's first five values
  // (the positioner's encoder reads the Position task's observation size).
  void position_levels(const tasks::KeeperTask& task, const float* obs, int levels[3]) const {
    std::int32_t decision[tasks::kPositionAxes];
    positioner_.act(task, obs, decision);
    int position_levels[tasks::kPositionAxes];
    tasks::action_levels(position_config_, kJointPositionAction, decision, position_levels);
    nearest_keeper_levels(task.config(), tasks::position_command(position_config_, position_levels), levels);
  }

  // The trigger has fired and not let go after the last decision.
  bool triggered() const { return state_.preparing_since_s >= 0.0; }
  // Past the trigger's wait: the catcher decides.
  bool catching() const { return state_.catching; }
  // The catcher said block at the last decision.
  bool catcher_blocks() const { return blocks_; }
  // The positioner made the last decision's walk (else it was held, or the trigger had fired).
  bool positioner_decided() const { return positioner_decided_; }

 private:
  PositionAgent positioner_;
  tasks::PositionConfig position_config_;
  SarsaAgent catcher_;
  tasks::CatchConfig catch_config_;
  BHumanCatchConfig trigger_;
  mutable BHumanCatchState state_;
  mutable bool blocks_ = false, positioner_decided_ = false;
  mutable double position_time_s_ = -1.0;  // scene time of the positioner's held decision, or -1
  mutable int held_levels_[3] = {};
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

class OracleKeeper : public HandCodedKeeper<OracleKeeper, tasks::KeeperTask> {
 public:
  // Plans the episode at its first decision (time zero), then follows the plan.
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
    std::int32_t action[tasks::kKeeperAxes];
    for (int i = 0; i < 100000 && !probe.kicked() && !terminated; ++i) {
      follow(probe, KeeperPlan{}, {}, action);  // standing still
      probe.step(action, obs, &terminated);
    }
    const sim::BallState& ball = probe.scene().ball();
    const sim::Vec2 keeper = task.scene().keeper().pose().position;
    if (ball.velocity.norm() == 0.0) return keeper;
    // Where the world's ball stops (the oracle knows the episode's deceleration, drawn or not).
    const sim::Vec2 end = probe.scene().world_physics().stop_point(ball);
    sim::Vec2 spot = sim::closest_point_on_segment(keeper, ball.position, end);
    // In front of the goal line: a keeper behind it would stand in the goal.
    spot.x = std::max(spot.x, goal_line_centre(task).x);
    return spot;
  }

 private:
  // The plan's action now: walk (or stand) and, once its time after the kick has come, the motion.
  static void follow(const tasks::KeeperTask& task, const KeeperPlan& plan, sim::Vec2 spot, std::int32_t* action) {
    const int still = task.config().velocity_levels / 2;
    int levels[3] = {still, still, still};
    if (plan.walk) walk_levels_towards(task, spot, levels);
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

  mutable KeeperPlan plan_;
  mutable sim::Vec2 spot_{};
};

}  // namespace splkeeper::agents
