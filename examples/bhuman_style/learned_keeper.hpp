// A B-Human-style keeper module over the splkeeper runtime: each cognition frame it takes the
// robot's BallModel and RobotPose, builds the observations with the runtime (the simulator's own
// functions), asks the learned catching policy whether to block and the learned positioning policy
// for walk velocities, and returns the MotionRequest.
//
// The joining of the two behaviours is this module's simple rule (block when the catching policy
// says so while the ball rolls towards the keeper, position otherwise), not learned; the joined
// keeper task will replace it with one learned policy (deploy::PolicyTask's extension point).
#pragma once

#include <cmath>
#include <cstdint>

#include "representations.hpp"
#include "splkeeper/deploy/policy.hpp"

namespace bhuman_style {

namespace deploy = splkeeper::deploy;
namespace sim = splkeeper::sim;

class LearnedKeeper {
 public:
  // Seconds a block is held before the keeper may act again (B-Human's InterceptBall holds the
  // genuflect at least 2 s).
  static constexpr double kBlockHold_s = 2.0;
  // A ball seen longer ago than this is not acted on (B-Human's catch trigger: 100 ms).
  static constexpr std::uint32_t kBallSeenWithin_ms = 100;
  // Slower balls count as lying still (B-Human's ball filter: 80 mm/s).
  static constexpr float kRollingAbove_mm_s = 80.f;

  // Both policies stay owned by the caller and must outlive the module.
  LearnedKeeper(const deploy::Policy& catching, const deploy::Policy& positioning)
      : catching_(catching), positioning_(positioning) {}

  // One cognition frame: the motion request for the robot's current ball model and pose.
  MotionRequest update(const FrameInfo& frame, const BallModel& ball, const RobotPose& robot) {
    const sim::Pose2 keeper{{robot.translation.x, robot.translation.y}, robot.rotation};
    const sim::RobotFrame robot_frame = sim::RobotFrame::of(keeper);
    remember_ball(robot_frame, ball);
    MotionRequest request;
    decided_position_ = false;
    const double now_s = frame.time * 1e-3;
    if (blocking_ && now_s - block_start_s_ < kBlockHold_s) {
      request.motion = MotionRequest::keyframeMotion;
      request.keyframeMotionRequest = MotionRequest::genuflect;
      return request;
    }
    blocking_ = false;
    const bool ball_seen = frame.time - ball.timeWhenLastSeen <= kBallSeenWithin_ms;
    const bool rolling_towards_keeper = ball.estimate.velocity.x < -kRollingAbove_mm_s;
    if (ball_seen && rolling_towards_keeper && frames_seen_ >= 2) {
      catching_.observe_catch(robot_frame, perception_, catch_observation_);
      if (catching_.decide(catch_observation_) == splkeeper::tasks::kActionBlock) {
        blocking_ = true;
        block_start_s_ = now_s;
        request.motion = MotionRequest::keyframeMotion;
        request.keyframeMotionRequest = MotionRequest::genuflect;
        return request;
      }
    }
    if (!has_command_ || now_s - command_time_s_ >= positioning_.data().decision_period_s - 1e-6) {
      const sim::BallModelState& m = perception_.model;
      positioning_.observe_position(keeper, {m.x, m.y}, position_observation_);
      std::int32_t action[deploy::kMaxLearners] = {};
      positioning_.decide(position_observation_, action);
      positioning_.action_levels(action, levels_);
      positioning_.walk_command(levels_, command_);
      command_time_s_ = now_s;
      has_command_ = decided_position_ = true;
    }
    request.motion = MotionRequest::walk;
    request.walkSpeed.translation = {static_cast<float>(command_[0]), static_cast<float>(command_[1])};
    request.walkSpeed.rotation = static_cast<float>(command_[2]);
    return request;
  }

  // The last observations built (catching: 4 values, positioning: 5), for logging and tests.
  const float* catch_observation() const { return catch_observation_; }
  const float* position_observation() const { return position_observation_; }
  // Whether this frame made a positioning decision (one per the policy's decision period).
  bool decided_position() const { return decided_position_; }
  // The last positioning decision's (vx, vy, vtheta) levels.
  const int* levels() const { return levels_; }

 private:
  // The runtime reads the ball in the field frame, now and one frame before, as the simulator's
  // perception state holds it; B-Human's model is relative to the robot.
  void remember_ball(const sim::RobotFrame& robot, const BallModel& ball) {
    const BallState& e = ball.estimate;
    perception_.memory.previous_estimate = {{perception_.model.x, perception_.model.y},
                                            {perception_.model.vx, perception_.model.vy}};
    perception_.memory.previous_percept = perception_.memory.last_percept;
    const sim::Vec2 position = robot.to_field({e.position.x, e.position.y});
    const sim::Vec2 velocity = robot.direction_to_field({e.velocity.x, e.velocity.y});
    perception_.model.x = position.x, perception_.model.y = position.y;
    perception_.model.vx = velocity.x, perception_.model.vy = velocity.y;
    perception_.memory.last_percept = robot.to_field({ball.lastPerception.x, ball.lastPerception.y});
    ++frames_seen_;
  }

  const deploy::Policy& catching_;
  const deploy::Policy& positioning_;
  sim::PerceptionState perception_{};
  int frames_seen_ = 0;
  bool blocking_ = false;
  double block_start_s_ = 0.0;
  bool has_command_ = false;
  bool decided_position_ = false;
  double command_time_s_ = 0.0;
  int levels_[splkeeper::tasks::kPositionAxes] = {};
  double command_[splkeeper::tasks::kPositionAxes] = {};
  float catch_observation_[splkeeper::tasks::kCatchObservationSize] = {};
  float position_observation_[splkeeper::tasks::kPositionObservationSize] = {};
};

}  // namespace bhuman_style
