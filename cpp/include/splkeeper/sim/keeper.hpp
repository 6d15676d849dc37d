// The goalkeeper: omnidirectional walk under velocity and acceleration limits, and the block
// motion (the paper's "throw": spread legs, no side) as a timed state machine.
#pragma once

#include <algorithm>
#include <cmath>

#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/params.hpp"

namespace splkeeper::sim {

// Walking limits, motion timings and footprint. Defaults are the paper preset (Table III speeds,
// B-Human acceleration limits and genuflect timing).
struct KeeperParams {
  double max_forward_mm_s = 60.0;
  double max_backward_mm_s = 20.0;
  double max_sideways_mm_s = 40.0;
  double max_turn_deg_s = 20.0;
  // Acceleration limits towards a faster command and braking limits towards a slower one;
  // B-Human's per-step limits (x 75 / y 200 mm/s up, 300 / 240 down, 250 ms steps) per second.
  double accel_forward_mm_s2 = 300.0;
  double decel_forward_mm_s2 = 1200.0;
  double accel_sideways_mm_s2 = 800.0;
  double decel_sideways_mm_s2 = 960.0;
  double accel_turn_deg_s2 = 360.0;
  double decel_turn_deg_s2 = 720.0;
  // Footprint: a rectangle around the pose, half-depth along the heading, half-width across.
  double footprint_half_depth_mm = 50.0;
  double stand_half_width_mm = 80.0;   // feet apart while standing or walking
  double block_half_width_mm = 200.0;  // legs fully spread
  // Block motion timing (B-Human genuflect: about 0.35 s to full block, about 2 s until up).
  double block_spread_s = 0.35;  // from start to fully spread legs; the width grows linearly
  double block_down_s = 1.15;    // lying with spread legs
  double block_get_up_s = 0.5;   // getting up; the width shrinks back linearly
};

template <class V>
void visit_params(KeeperParams& p, V&& v) {
  v("max_forward_mm_s", p.max_forward_mm_s, 0.0, 2000.0, "forward walk speed limit, mm/s");
  v("max_backward_mm_s", p.max_backward_mm_s, 0.0, 2000.0, "backward walk speed limit, mm/s");
  v("max_sideways_mm_s", p.max_sideways_mm_s, 0.0, 2000.0, "sideways walk speed limit, mm/s");
  v("max_turn_deg_s", p.max_turn_deg_s, 0.0, 720.0, "turn rate limit, deg/s");
  v("accel_forward_mm_s2", p.accel_forward_mm_s2, 1.0, 1e5, "forward acceleration limit, mm/s^2");
  v("decel_forward_mm_s2", p.decel_forward_mm_s2, 1.0, 1e5, "forward braking limit, mm/s^2");
  v("accel_sideways_mm_s2", p.accel_sideways_mm_s2, 1.0, 1e5, "sideways acceleration limit, mm/s^2");
  v("decel_sideways_mm_s2", p.decel_sideways_mm_s2, 1.0, 1e5, "sideways braking limit, mm/s^2");
  v("accel_turn_deg_s2", p.accel_turn_deg_s2, 1.0, 1e5, "turn acceleration limit, deg/s^2");
  v("decel_turn_deg_s2", p.decel_turn_deg_s2, 1.0, 1e5, "turn braking limit, deg/s^2");
  v("footprint_half_depth_mm", p.footprint_half_depth_mm, 1.0, 500.0, "footprint half-depth along the heading, mm");
  v("stand_half_width_mm", p.stand_half_width_mm, 1.0, 1000.0, "footprint half-width standing, mm");
  v("block_half_width_mm", p.block_half_width_mm, 1.0, 2000.0, "footprint half-width with legs spread, mm");
  v("block_spread_s", p.block_spread_s, 0.0, 5.0, "time from block start to full spread, s");
  v("block_down_s", p.block_down_s, 0.0, 30.0, "time lying with spread legs, s");
  v("block_get_up_s", p.block_get_up_s, 0.0, 30.0, "time to get up after a block, s");
}

// Refuses keeper parameters that contradict each other.
inline void check_keeper(KeeperParams& p) {
  check_params("keeper", p);
  if (p.block_half_width_mm < p.stand_half_width_mm)
    fail("keeper.block_half_width_mm = ", p.block_half_width_mm, " is smaller than keeper.stand_half_width_mm = ",
         p.stand_half_width_mm);
}

// What the keeper's body is doing.
enum class MotionState { kStanding = 0, kWalking = 1, kBlocking = 2, kDown = 3, kGettingUp = 4 };

inline const char* motion_name(MotionState m) {
  switch (m) {
    case MotionState::kStanding: return "standing";
    case MotionState::kWalking: return "walking";
    case MotionState::kBlocking: return "blocking";
    case MotionState::kDown: return "down";
    case MotionState::kGettingUp: return "getting_up";
  }
  return "unknown";
}

// Walk velocity in the robot frame: x forward, y left (mm/s), turn (rad/s).
struct WalkVelocity {
  double x = 0.0;
  double y = 0.0;
  double theta = 0.0;
};

// Keeper pose, walk and motion state, advanced by the scene.
class Keeper {
 public:
  explicit Keeper(const KeeperParams& params = {}) : params_(params) {}

  const KeeperParams& params() const { return params_; }
  const Pose2& pose() const { return pose_; }
  // The robot frame at the current pose (heading cosine and sine cached).
  const RobotFrame& frame() const { return frame_; }
  const WalkVelocity& commanded() const { return commanded_; }
  const WalkVelocity& velocity() const { return velocity_; }
  MotionState motion() const { return motion_; }
  // Time spent in the current motion state, s.
  double motion_time_s() const { return motion_time_s_; }
  bool is_walking_capable() const {
    return motion_ == MotionState::kStanding || motion_ == MotionState::kWalking;
  }

  // Places the keeper standing still at a pose.
  void place(const Pose2& pose) {
    pose_ = pose;
    pose_.theta = normalize_angle(pose.theta);
    frame_ = RobotFrame::of(pose_);
    commanded_ = velocity_ = {};
    motion_ = MotionState::kStanding;
    motion_time_s_ = 0.0;
  }

  // Sets the walk command (robot frame), clipped to the walking limits. Ignored while blocking.
  void command(WalkVelocity v) {
    if (!is_walking_capable()) return;
    commanded_.x = std::clamp(v.x, -params_.max_backward_mm_s, params_.max_forward_mm_s);
    commanded_.y = std::clamp(v.y, -params_.max_sideways_mm_s, params_.max_sideways_mm_s);
    const double max_turn = params_.max_turn_deg_s * kRadPerDeg;
    commanded_.theta = std::clamp(v.theta, -max_turn, max_turn);
  }

  // Starts the block motion; the walk stops at once (the motion engine switches motions).
  void start_block() {
    if (!is_walking_capable()) return;
    motion_ = MotionState::kBlocking;
    motion_time_s_ = 0.0;
    commanded_ = velocity_ = {};
  }

  // Footprint half-width at the current motion state, mm.
  double half_width_mm() const {
    const double stand = params_.stand_half_width_mm, spread = params_.block_half_width_mm;
    switch (motion_) {
      case MotionState::kBlocking:
        return params_.block_spread_s > 0.0
                   ? stand + (spread - stand) * std::min(1.0, motion_time_s_ / params_.block_spread_s)
                   : spread;
      case MotionState::kDown: return spread;
      case MotionState::kGettingUp:
        return params_.block_get_up_s > 0.0
                   ? spread - (spread - stand) * std::min(1.0, motion_time_s_ / params_.block_get_up_s)
                   : stand;
      default: return stand;
    }
  }

  // Advances walk and motion by dt seconds.
  void advance(double dt) {
    motion_time_s_ += dt;
    // A long step may pass through several motion phases.
    for (;;) {
      if (motion_ == MotionState::kBlocking && motion_time_s_ >= params_.block_spread_s)
        next_motion(MotionState::kDown, params_.block_spread_s);
      else if (motion_ == MotionState::kDown && motion_time_s_ >= params_.block_down_s)
        next_motion(MotionState::kGettingUp, params_.block_down_s);
      else if (motion_ == MotionState::kGettingUp && motion_time_s_ >= params_.block_get_up_s)
        next_motion(MotionState::kStanding, params_.block_get_up_s);
      else
        break;
    }
    if (!is_walking_capable()) return;
    const WalkVelocity start = velocity_;
    if (velocity_.x != commanded_.x || velocity_.y != commanded_.y || velocity_.theta != commanded_.theta) {
      const double deg = kRadPerDeg;
      velocity_.x = approach(velocity_.x, commanded_.x, params_.accel_forward_mm_s2 * dt, params_.decel_forward_mm_s2 * dt);
      velocity_.y = approach(velocity_.y, commanded_.y, params_.accel_sideways_mm_s2 * dt, params_.decel_sideways_mm_s2 * dt);
      velocity_.theta = approach(velocity_.theta, commanded_.theta, params_.accel_turn_deg_s2 * deg * dt,
                                 params_.decel_turn_deg_s2 * deg * dt);
    }
    const bool moving = velocity_.x != 0.0 || velocity_.y != 0.0 || velocity_.theta != 0.0 || start.x != 0.0 ||
                        start.y != 0.0 || start.theta != 0.0;
    const MotionState walk_state = moving ? MotionState::kWalking : MotionState::kStanding;
    if (walk_state != motion_) { motion_ = walk_state; motion_time_s_ = 0.0; }
    if (!moving) return;
    // Mean velocity over the step: exact for the linear ramps of the acceleration limits, so the
    // path hardly depends on the step length.
    const double turn = 0.5 * (start.theta + velocity_.theta) * dt;
    double c = frame_.cos_theta, s = frame_.sin_theta;
    if (turn != 0.0) {
      // Rotates the cached heading by the sub-step's turn (a few mrad: the series is exact to
      // rounding there) instead of calling sin and cos every sub-step.
      double cos_turn, sin_turn;
      if (std::abs(turn) < 0.05) {
        const double t2 = turn * turn;
        cos_turn = 1.0 - t2 * (0.5 - t2 * (1.0 / 24.0 - t2 / 720.0));
        sin_turn = turn * (1.0 - t2 * (1.0 / 6.0 - t2 * (1.0 / 120.0 - t2 / 5040.0)));
      } else {
        cos_turn = std::cos(turn);
        sin_turn = std::sin(turn);
      }
      const double c1 = c * cos_turn - s * sin_turn, s1 = s * cos_turn + c * sin_turn;
      // Walks along the mean of the start and end headings (the arc's chord direction).
      c = 0.5 * (c + c1);
      s = 0.5 * (s + s1);
      frame_.cos_theta = c1;
      frame_.sin_theta = s1;
      pose_.theta = normalize_angle(pose_.theta + turn);
    }
    pose_.position += Vec2{0.5 * (start.x + velocity_.x), 0.5 * (start.y + velocity_.y)}.rotated(c, s) * dt;
    frame_.origin = pose_.position;
  }

  // Field-frame velocity of the keeper's body centre, mm/s.
  Vec2 field_velocity() const { return frame_.direction_to_field({velocity_.x, velocity_.y}); }

  // Keeps the keeper's centre inside a rectangle of the field frame (e.g. the carpet).
  void clamp_position(double min_x, double max_x, double min_y, double max_y) {
    pose_.position.x = std::clamp(pose_.position.x, min_x, max_x);
    pose_.position.y = std::clamp(pose_.position.y, min_y, max_y);
    frame_.origin = pose_.position;
  }

 private:
  // Moves `current` towards `target`, speeding up by at most `up` and slowing by at most `down`.
  static double approach(double current, double target, double up, double down) {
    const bool speeding_up = (current >= 0.0 && target > current) || (current <= 0.0 && target < current);
    const double limit = speeding_up ? up : down;
    const double delta = std::clamp(target - current, -limit, limit);
    // Braking through zero switches to accelerating the other way: never overshoot zero.
    const double next = current + delta;
    if (!speeding_up && ((current > 0.0 && next < 0.0) || (current < 0.0 && next > 0.0))) return 0.0;
    return next;
  }

  void next_motion(MotionState next, double duration) {
    motion_ = next;
    motion_time_s_ -= duration;
  }

  KeeperParams params_;
  Pose2 pose_;
  RobotFrame frame_;
  WalkVelocity commanded_;
  WalkVelocity velocity_;
  MotionState motion_ = MotionState::kStanding;
  double motion_time_s_ = 0.0;
};

}  // namespace splkeeper::sim
