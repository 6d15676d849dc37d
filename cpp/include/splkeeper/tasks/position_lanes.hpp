// The positioning task's part of the walking lanes (sim/walk_lanes.hpp): most positioning steps
// are plain walks, in which the ball rests and the keeper walks with small turns. The task gives
// each action's walk command, and its reward and observation.
#pragma once

#include <cstdint>
#include <vector>

#include "splkeeper/sim/walk_lanes.hpp"
#include "splkeeper/tasks/position.hpp"

namespace splkeeper::tasks {

class PositionWalkHooks {
 public:
  using Task = PositionTask;
  using Lane = sim::NoLaneFields;
  struct Constants {
    sim::Vec2 goal_center;
    double goal_radius_mm, angle_factor_deg;
    int observation_source;
  };

  explicit PositionWalkHooks(const PositionTask& task)
      : constants_{task.scene().field().goal_center(), task.goal_radius(), task.config().angle_factor_deg,
                   task.config().observation_source},
        config_(task.config()),
        joint_action_(task.joint_action()) {
    // Each axis's commands, clipped to the walking limits: Keeper::command's values, once.
    for (int level = 0; level < config_.velocity_levels; ++level) {
      const int levels[kPositionAxes] = {level, level, level};
      commands_.push_back(sim::clip_walk_command(task.scene().keeper().params(), position_command(config_, levels)));
    }
  }
  const Constants& constants() const { return constants_; }
  // The walk command (robot frame: mm/s, mm/s, rad/s) of an action, clipped to the limits.
  sim::WalkVelocity command(const std::int32_t* action) const {
    int levels[kPositionAxes];
    action_levels(config_, joint_action_, action, levels);
    return {commands_[levels[0]].x, commands_[levels[1]].y, commands_[levels[2]].theta};
  }

  static bool may_enter(const PositionTask& /*task*/) { return true; }
  static void released(PositionTask& task, const Lane& /*lane*/) { task.record_step_from_scene(); }

  template <class F>
  static void with_variant(const Constants& k, F&& f) {
    with_observation_source(k.observation_source, f);
  }
  // PositionTask::step_values of a lane: its keeper, the true ball and the ball it sees.
  template <class Source>
  SPLKEEPER_LANE_INLINE static double step_values(const Constants& k, const sim::Pose2& keeper, sim::Vec2 ball,
                                                  const sim::PerceptionState& p, Lane& /*lane*/, float* obs) {
    const PositionStepValues v = position_step_values(k.goal_center, k.goal_radius_mm, k.angle_factor_deg, keeper,
                                                      ball, seen_ball<Source::value>(ball, p));
    write_position_observation(v.observation, obs);
    return v.reward.total;
  }

 private:
  Constants constants_;
  PositionConfig config_;
  bool joint_action_;
  std::vector<sim::WalkVelocity> commands_;  // per level (mm/s, mm/s, rad/s), each axis clipped
};

// The batch env keeps the scenes whose steps are plain walks in these lanes.
class PositionLanes : public sim::WalkLanes<PositionWalkHooks> {};

}  // namespace splkeeper::tasks
