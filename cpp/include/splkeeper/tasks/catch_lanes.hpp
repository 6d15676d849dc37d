// The catching task's part of the free-roll lanes (sim/free_roll_lanes.hpp): most catching steps
// are one camera frame in which the keeper stands and the ball rolls free of the keeper and the
// goal. A step's catching possibility and whether the ball passes the keeper are the task's;
// a blocking action, a passing ball or the end of the episode is stepped by the task itself.
#pragma once

#include <cstdint>

#include "splkeeper/sim/free_roll_lanes.hpp"
#include "splkeeper/tasks/catch.hpp"

namespace splkeeper::tasks {

// What a Catch lane keeps: the catching possibility before the frame, whether the frame's ball
// passes the keeper, and the catching possibility of the last step that went on here.
struct CatchFreeRollLane {
  double possible, passed, last_possible;
};
template <class V>
constexpr SPLKEEPER_LANE_INLINE void visit_fields(CatchFreeRollLane& t, V&& v) {
  v("possible", t.possible), v("passed", t.passed), v("last_possible", t.last_possible);
}

class CatchFreeRollHooks {
 public:
  using Task = CatchTask;
  using Lane = CatchFreeRollLane;
  struct Constants {
    double deceleration_mm_s2, frame_s, catching_threshold_mm;
    double paper_reward_scale;  // CatchTask::paper_reward_scale
    int observation_source, previous_position;
  };

  explicit CatchFreeRollHooks(const CatchTask& task)
      : constants_{task.scene().physics().deceleration(), task.scene().perception().frame_period_s(),
                   task.config().catching_threshold_mm, CatchTask::paper_reward_scale(task.config().reward),
                   task.config().observation_source, task.config().previous_position} {}
  const Constants& constants() const { return constants_; }

  // One frame per decision and no block yet: each step is a stand or a block.
  static bool may_enter(const CatchTask& task) { return task.frames_per_decision() == 1 && !task.blocked(); }
  static bool steps(const std::int32_t* action) { return action[0] == kActionStand; }
  static void released(CatchTask& task, const Lane& lane) { task.begin_step(lane.last_possible != 0.0); }
  static double finish_ended(CatchTask& task, const Lane& lane, std::uint32_t events, float* obs, bool* terminated) {
    task.begin_step(lane.possible != 0.0);
    return task.finish_stand(events, obs, terminated);
  }

  // The catching possibility of the ball the action sees, and whether the ball rolls past the
  // keeper's y-axis in the frame.
  SPLKEEPER_LANE_INLINE static void before_frame(const Constants& k, const sim::RobotFrame& keeper,
                                                 const sim::BallState& ball, sim::Vec2 rolled, Lane& lane) {
    const sim::BallState seen{keeper.to_local(ball.position), keeper.direction_to_local(ball.velocity)};
    lane.possible = catching_possibility(sim::BallPhysics(k.deceleration_mm_s2), seen, k.catching_threshold_mm);
    lane.passed = keeper.to_local(rolled).x < 0.0 ? 1.0 : 0.0;
  }
  // A stand goes on unless the ball passed the keeper; its reward is standing's.
  SPLKEEPER_LANE_INLINE static sim::LaneStep step_end(const Constants& k, double quiet, Lane& lane) {
    const sim::LaneStep step{quiet * (lane.passed == 0.0 ? 1.0 : 0.0),
                             CatchTask::stand_reward(k.paper_reward_scale, lane.possible != 0.0)};
    lane.last_possible = step.going != 0.0 ? lane.possible : lane.last_possible;
    return step;
  }
  template <class F>
  static void with_variant(const Constants& k, F&& f) {
    with_observation_choice(k.observation_source, k.previous_position, f);
  }
  template <class Source, class Previous>
  SPLKEEPER_LANE_INLINE static void observe(const Constants& k, const sim::RobotFrame& keeper,
                                            const sim::PerceptionState& p, float* obs) {
    catch_observation<Source::value, Previous::value>(k.deceleration_mm_s2, k.frame_s, keeper, p, obs);
  }

 private:
  Constants constants_;
};

// The batch env keeps the scenes that stand and watch the ball roll in these lanes.
class CatchLanes : public sim::FreeRollLanes<CatchFreeRollHooks> {};

}  // namespace splkeeper::tasks
