// The positioning task (paper, Section IV.B): every decision period the keeper commands
// omnidirectional walk velocities that keep it between ball and goal, and clears the ball when
// it comes close. Observation and reward are built from geometric relations of goal, keeper
// and ball (see `PositionGeometry`).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/params.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/tasks/common.hpp"
#include "splkeeper/tasks/position_observation.hpp"

namespace splkeeper::tasks {

// The paper's reward, equations (1)-(5).
struct PositionReward {
  double angle_error_deg;     // (1) |alpha_GTR - alpha_GTB|
  double distance_error_mm;   // |dist_GTR - goalieRef|
  double positioning;         // (3) r_p
  double ball;                // (4) r_b
  double total;               // (5) r = r_p + r_b
};

// Equations (1)-(5) from |R - G|, the direction of R seen from G (rad) and the ball B (field
// frame).
SPLKEEPER_LANE_INLINE PositionReward position_reward(sim::Vec2 goal_center, double goal_radius, double dist_gtr,
                                                     double angle_gtr_rad, sim::Vec2 ball, double angle_factor_deg) {
  const sim::Vec2 gb = ball - goal_center;
  const double dist_gtb = gb.norm();
  const double goalie_ref = 0.5 * dist_gtb < goal_radius ? 0.5 * dist_gtb : goal_radius;  // (2)
  PositionReward r;
  r.angle_error_deg = std::abs(angle_gtr_rad - gb.angle()) * sim::kDegPerRad;  // (1)
  r.distance_error_mm = std::abs(dist_gtr - goalie_ref);
  r.positioning = -r.angle_error_deg / angle_factor_deg - r.distance_error_mm / goal_radius;  // (3)
  r.ball = (dist_gtb < goal_radius ? dist_gtb : goal_radius) / goal_radius;                   // (4)
  r.total = r.positioning + r.ball;                                                            // (5)
  return r;
}

// Equations (1)-(5) from the keeper's position R and the ball B (field frame).
inline PositionReward position_reward(sim::Vec2 goal_center, double goal_radius, sim::Vec2 keeper, sim::Vec2 ball,
                                      double angle_factor_deg) {
  const sim::Vec2 gr = keeper - goal_center;
  return position_reward(goal_center, goal_radius, gr.norm(), gr.angle(), ball, angle_factor_deg);
}

// Everything a step of the positioning task computes from the scene it ends in: the reward and
// distance of the true ball B, and the observation of the ball the keeper sees (before the
// clip to Table II). Branch-free: the batch envs compute it for many scenes in SIMD lanes.
struct PositionStepValues {
  PositionReward reward;
  double dist_gtb_mm;
  double observation[kPositionObservationSize];
};

SPLKEEPER_LANE_INLINE PositionStepValues position_step_values(sim::Vec2 goal_center, double goal_radius,
                                                              double angle_factor_deg, const sim::Pose2& keeper,
                                                              sim::Vec2 ball, sim::Vec2 seen_ball) {
  PositionStepValues v;
  const sim::Vec2 gr = keeper.position - goal_center;
  const double dist_gtr = gr.norm(), angle_gtr = gr.angle();  // shared by reward and observation
  v.reward = position_reward(goal_center, goal_radius, dist_gtr, angle_gtr, ball, angle_factor_deg);
  v.dist_gtb_mm = (ball - goal_center).norm();
  position_observation_values(goal_center, goal_radius, keeper, seen_ball, dist_gtr, angle_gtr, v.observation);
  return v;
}

// Walk command (robot frame: mm/s, mm/s, rad/s) of per-axis action levels (position_command_values).
template <class Config>
sim::WalkVelocity position_command(const Config& c, const int levels[kPositionAxes]) {
  double command[kPositionAxes];
  position_command_values(c, levels, command);
  return {command[0], command[1], command[2]};
}

// An open-play start (the positioning task, the keeper task's open play): the ball at a uniform
// distance and bearing from the goal centre, the keeper uniform in the goal area with a uniform
// heading, drawn again (32 times at most) until the ball lies in the field and farther than
// `clearance_mm` plus its radius from the keeper. `c` has the ball and keeper start keys.
template <class Config>
void sample_open_play(const Config& c, sim::Scene& scene, double clearance_mm, sim::Vec2& ball, sim::Pose2& keeper) {
  sim::Rng& rng = scene.rng();
  const sim::Field& field = scene.field();
  const sim::FieldParams& fp = field.params;
  const double r = scene.config().ball.radius_mm;
  for (int attempt = 0;; ++attempt) {
    const double distance = rng.uniform(c.ball_distance_min_mm, c.ball_distance_max_mm);
    const double angle = rng.uniform(-c.ball_angle_max_deg, c.ball_angle_max_deg) * sim::kRadPerDeg;
    ball = field.goal_center() + sim::Vec2{std::cos(angle), std::sin(angle)} * distance;
    keeper.position = {rng.uniform(field.goal_line_x(), field.goal_line_x() + fp.goal_area_depth_mm),
                       rng.uniform(-0.5 * fp.goal_area_width_mm, 0.5 * fp.goal_area_width_mm)};
    keeper.theta = rng.uniform(-c.keeper_heading_max_deg, c.keeper_heading_max_deg) * sim::kRadPerDeg;
    const bool in_field = ball.x > field.goal_line_x() + r && std::abs(ball.y) < 0.5 * fp.width_mm - r;
    if ((in_field && (ball - keeper.position).norm() > clearance_mm + r) || attempt >= 32) break;
  }
}

// What a step of the positioning task reports besides the reward.
struct PositionStepInfo {
  PositionReward reward{};
  Outcome outcome = Outcome::kNone;  // kGoal when the ball went in, kWide when it left the field
  bool ball_touched = false;         // the keeper has touched the ball this episode
  double dist_gtb_mm = 0.0;          // true ball distance from the goal centre
};

class PositionLanes;

class PositionTask : public SceneTask<PositionConfig> {
 public:
  static constexpr int kObservationSize = kPositionObservationSize;
  // The batch env keeps the scenes whose steps are plain walks in these lanes.
  using SceneLanes = PositionLanes;

  PositionTask(const sim::SceneConfig& scene_config, const PositionConfig& config, bool joint_action)
      : SceneTask(scene_config, config), joint_action_(joint_action) {}

  bool joint_action() const { return joint_action_; }
  TaskSpec spec() const { return position_spec(config_, joint_action_); }
  int action_width() const { return joint_action_ ? 1 : kPositionAxes; }
  const PositionStepInfo& last_info() const { return info_; }
  double start_dist_gtb_mm() const { return start_dist_gtb_mm_; }
  double goal_radius() const { return scene_.field().goal_radius(); }

  // Geometry of the true scene.
  PositionGeometry true_geometry() const {
    return position_geometry(scene_.field().goal_center(), goal_radius(), scene_.keeper().pose(), scene_.ball().position);
  }

  // Walk command (robot frame: mm/s, mm/s, rad/s) of per-axis action levels.
  sim::WalkVelocity command_of(const int levels[kPositionAxes]) const { return position_command(config_, levels); }

  // Samples a new episode and writes the first observation.
  void reset(float* obs) {
    sim::Rng& rng = scene_.rng();
    const sim::Footprint& feet = scene_.keeper().motions().standing();
    sim::Vec2 ball;
    sim::Pose2 keeper;
    sample_open_play(config_, scene_, feet.half_width_mm + feet.half_depth_mm, ball, keeper);
    scene_.place({ball, {0.0, 0.0}}, keeper);
    if (config_.ball_rolling) {
      const sim::Vec2 target{scene_.field().goal_line_x(),
                             rng.uniform(-config_.shot_target_half_width_mm, config_.shot_target_half_width_mm)};
      const sim::Vec2 d = target - ball;
      scene_.kick(d * (rng.uniform(config_.ball_speed_min_mm_s, config_.ball_speed_max_mm_s) / std::max(d.norm(), 1e-9)));
    }
    start_dist_gtb_mm_ = (ball - scene_.field().goal_center()).norm();
    info_ = {};
    info_.dist_gtb_mm = start_dist_gtb_mm_;
    observe(obs);
  }

  // Applies an action (one joint index, or one level per axis) for one decision period.
  double step(const std::int32_t* action, float* obs, bool* terminated) {
    begin_step(action);
    const std::uint32_t events = scene_.step_frames(frames_per_decision_);
    const PositionStepValues v = step_values();
    record_step(v, events);
    *terminated = info_.outcome != Outcome::kNone;
    write_position_observation(v.observation, obs);
    return v.reward.total;
  }

  // The start of `step`: the keeper takes the action's walk command.
  void begin_step(const std::int32_t* action) {
    int levels[kPositionAxes];
    action_levels(config_, joint_action_, action, levels);
    scene_.keeper().command(command_of(levels));
  }
  // What `step` records of a step without events whose frames and values ran elsewhere
  // (PositionLanes), from the scene that step ended in.
  void record_step_from_scene() { record_step(step_values(), sim::kEventNone); }

  // Writes (alpha_GTR, alpha_RTP, alpha_RTB, dist_GTR, dist_RTB), clipped to Table II.
  void observe(float* obs) const { write_position_observation(step_values().observation, obs); }

 private:
  PositionStepValues step_values() const {
    const sim::Vec2 ball = scene_.ball().position;
    return position_step_values(scene_.field().goal_center(), goal_radius(), config_.angle_factor_deg,
                                scene_.keeper().pose(), ball,
                                seen_ball(config_.observation_source, ball, scene_.perception().state()));
  }

  void record_step(const PositionStepValues& v, std::uint32_t events) {
    info_.reward = v.reward;
    info_.ball_touched = scene_.ball_touched_keeper();
    info_.dist_gtb_mm = v.dist_gtb_mm;
    info_.outcome = goal_or_out(events);
  }

  bool joint_action_;
  double start_dist_gtb_mm_ = 0.0;
  PositionStepInfo info_;
};

}  // namespace splkeeper::tasks
