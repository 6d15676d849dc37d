// The positioning task (paper, Section IV.B): every decision period the keeper commands
// omnidirectional walk velocities that keep it between ball and goal, and clears the ball when
// it comes close. Observation and reward are built from geometric relations of goal, keeper
// and ball (see `PositionGeometry`).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iterator>
#include <type_traits>

#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/params.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/tasks/common.hpp"
#include "splkeeper/tasks/spec.hpp"

namespace splkeeper::tasks {

// Task constants; the defaults reproduce the paper (Tables II and III, equations (1)-(5)).
struct PositionConfig {
  double decision_period_s = 0.2;
  // Table III command ranges; each axis is split into `velocity_levels` evenly spaced commands.
  double vx_min_mm_s = -20.0;
  double vx_max_mm_s = 60.0;
  double vy_min_mm_s = -40.0;
  double vy_max_mm_s = 40.0;
  double vtheta_min_deg_s = -20.0;
  double vtheta_max_deg_s = 20.0;
  int velocity_levels = 5;
  // Equation (3): the angle error (deg) is divided by this factor.
  double angle_factor_deg = 90.0;
  // Ball start: in front of the goal at a uniform distance and bearing from the goal centre.
  double ball_distance_min_mm = 400.0;
  double ball_distance_max_mm = 2000.0;
  double ball_angle_max_deg = 70.0;
  int ball_rolling = 0;  // 1: the ball starts rolling towards the goal line
  double ball_speed_min_mm_s = 200.0;
  double ball_speed_max_mm_s = 800.0;
  double shot_target_half_width_mm = 1500.0;  // rolling balls aim within +- this on the goal line
  // Keeper start: uniform in the goal area with a uniform heading.
  double keeper_heading_max_deg = 90.0;
  int observation_source = 0;  // ObservationSource
};

template <class V>
void visit_params(PositionConfig& p, V&& v) {
  v("decision_period_s", p.decision_period_s, 1e-3, 5.0, "time between decisions, s (rounded to whole camera frames)");
  v("vx_min_mm_s", p.vx_min_mm_s, -2000.0, 2000.0, "slowest forward command (negative: backwards), mm/s");
  v("vx_max_mm_s", p.vx_max_mm_s, -2000.0, 2000.0, "fastest forward command, mm/s");
  v("vy_min_mm_s", p.vy_min_mm_s, -2000.0, 2000.0, "rightmost sideways command, mm/s");
  v("vy_max_mm_s", p.vy_max_mm_s, -2000.0, 2000.0, "leftmost sideways command, mm/s");
  v("vtheta_min_deg_s", p.vtheta_min_deg_s, -720.0, 720.0, "clockwise-most turn command, deg/s");
  v("vtheta_max_deg_s", p.vtheta_max_deg_s, -720.0, 720.0, "counter-clockwise-most turn command, deg/s");
  v("velocity_levels", p.velocity_levels, 2, 101, "commands per velocity axis");
  v("angle_factor_deg", p.angle_factor_deg, 1e-3, 1e4, "equation (3): angle error divisor, deg");
  v("ball_distance_min_mm", p.ball_distance_min_mm, 0.0, 10000.0, "closest ball start from the goal centre, mm");
  v("ball_distance_max_mm", p.ball_distance_max_mm, 0.0, 10000.0, "farthest ball start from the goal centre, mm");
  v("ball_angle_max_deg", p.ball_angle_max_deg, 0.0, 90.0, "ball start bearing from the goal centre within +-, deg");
  v("ball_rolling", p.ball_rolling, 0, 1, "1: the ball starts rolling towards the goal line");
  v("ball_speed_min_mm_s", p.ball_speed_min_mm_s, 0.0, 20000.0, "slowest rolling start, mm/s");
  v("ball_speed_max_mm_s", p.ball_speed_max_mm_s, 0.0, 20000.0, "fastest rolling start, mm/s");
  v("shot_target_half_width_mm", p.shot_target_half_width_mm, 0.0, 10000.0,
    "rolling balls aim within +- this on the goal line, mm");
  v("keeper_heading_max_deg", p.keeper_heading_max_deg, 0.0, 180.0, "keeper start heading within +-, deg");
  v("observation_source", p.observation_source, 0, 2, "0 = ball model estimate, 1 = raw percept, 2 = true");
}

inline void check_position_config(PositionConfig& c) {
  sim::check_params("position", c);
  const auto ordered = [](const char* low_key, double low, const char* high_key, double high) {
    if (high < low) sim::fail("position.", high_key, " = ", high, " is below position.", low_key, " = ", low);
  };
  ordered("vx_min_mm_s", c.vx_min_mm_s, "vx_max_mm_s", c.vx_max_mm_s);
  ordered("vy_min_mm_s", c.vy_min_mm_s, "vy_max_mm_s", c.vy_max_mm_s);
  ordered("vtheta_min_deg_s", c.vtheta_min_deg_s, "vtheta_max_deg_s", c.vtheta_max_deg_s);
  ordered("ball_distance_min_mm", c.ball_distance_min_mm, "ball_distance_max_mm", c.ball_distance_max_mm);
  ordered("ball_speed_min_mm_s", c.ball_speed_min_mm_s, "ball_speed_max_mm_s", c.ball_speed_max_mm_s);
}

// The spec. Observation (Table II): the relations of goal centre G, keeper R and ball B.
inline constexpr int kPositionObservationSize = 5;
inline constexpr const char* kPositionObservationNames[kPositionObservationSize] = {
    "alpha_GTR", "alpha_RTP", "alpha_RTB", "dist_GTR", "dist_RTB"};
inline constexpr const char* kPositionObservationUnits[kPositionObservationSize] = {"deg", "deg", "deg", "mm", "mm"};
inline constexpr float kPositionObservationLow[kPositionObservationSize] = {-90.f, -120.f, -120.f, 0.f, 0.f};
inline constexpr float kPositionObservationHigh[kPositionObservationSize] = {90.f, 120.f, 120.f, 1500.f, 1500.f};
// Actions (Table III): a velocity level per axis, or one joint index of all three (Vx major).
inline constexpr int kPositionAxes = 3;
inline constexpr const char* kPositionAxisNames[kPositionAxes] = {"vx level", "vy level", "vtheta level"};
inline constexpr Outcome kPositionOutcomes[] = {Outcome::kGoal, Outcome::kWide};

inline TaskSpec position_spec(const PositionConfig& c, bool joint_action) {
  const int n = c.velocity_levels;
  ActionSpec action;
  if (joint_action) {
    action.sizes[0] = n * n * n;
    action.names[0] = "joint level index";
  } else {
    action.kind = ActionKind::kMultiDiscrete;
    action.width = kPositionAxes;
    for (int i = 0; i < kPositionAxes; ++i) {
      action.sizes[i] = n;
      action.names[i] = kPositionAxisNames[i];
    }
  }
  const ObservationSpec observation{kPositionObservationSize, kPositionObservationNames, kPositionObservationUnits,
                                    kPositionObservationLow, kPositionObservationHigh};
  // 200 decisions: 40 s at the paper's 0.2 s decision period.
  return {"position", observation, action, kPositionOutcomes, static_cast<int>(std::size(kPositionOutcomes)), 200};
}

// The relations of goal centre G, keeper R (heading theta) and ball B that the observation and
// the reward are made of. Angles in degrees, distances in mm.
struct PositionGeometry {
  double alpha_gtr_deg;    // direction of R seen from G, from the field's x-axis
  double alpha_gtb_deg;    // direction of B seen from G, from the field's x-axis
  double alpha_rtp_deg;    // bearing of the target point P in the keeper's frame
  double alpha_rtb_deg;    // bearing of the ball in the keeper's frame
  double dist_gtr_mm;      // |R - G|
  double dist_gtb_mm;      // |B - G|
  double dist_rtb_mm;      // |B - R|
  double goalie_ref_mm;    // equation (2): min(goalRadius, dist_GTB / 2)
  sim::Vec2 target_point;  // P: on the goal-ball line, goalie_ref from G (field frame)
};

// The observation's part of the geometry, given |R - G| and the direction of R seen from G (rad)
// (which the reward needs too): fills alpha_gtr, alpha_rtp, alpha_rtb, the three distances,
// goalie_ref and P, but not alpha_gtb. The keeper's heading lies in (-pi, pi], as Keeper keeps it.
SPLKEEPER_LANE_INLINE void position_observation_geometry(sim::Vec2 goal_center, double goal_radius,
                                                         const sim::Pose2& keeper, sim::Vec2 ball, double dist_gtr,
                                                         double angle_gtr_rad, PositionGeometry& g) {
  const sim::Vec2 gb = ball - goal_center, rb = ball - keeper.position;
  g.dist_gtr_mm = dist_gtr;
  g.dist_gtb_mm = gb.norm();
  g.dist_rtb_mm = rb.norm();
  g.alpha_gtr_deg = angle_gtr_rad * sim::kDegPerRad;
  // Differences of two angles in (-pi, pi]: one wrap does what normalize_angle does.
  g.alpha_rtb_deg = sim::wrap_angle_once(rb.angle() - keeper.theta) * sim::kDegPerRad;
  g.goalie_ref_mm = 0.5 * g.dist_gtb_mm < goal_radius ? 0.5 * g.dist_gtb_mm : goal_radius;
  const sim::Vec2 direction = g.dist_gtb_mm > 1e-9 ? gb * (1.0 / g.dist_gtb_mm) : sim::Vec2{1.0, 0.0};
  g.target_point = goal_center + direction * g.goalie_ref_mm;
  g.alpha_rtp_deg = sim::wrap_angle_once((g.target_point - keeper.position).angle() - keeper.theta) * sim::kDegPerRad;
}

inline PositionGeometry position_geometry(sim::Vec2 goal_center, double goal_radius, const sim::Pose2& keeper,
                                          sim::Vec2 ball) {
  PositionGeometry g;
  const sim::Vec2 gr = keeper.position - goal_center;
  position_observation_geometry(goal_center, goal_radius, keeper, ball, gr.norm(), gr.angle(), g);
  g.alpha_gtb_deg = (ball - goal_center).angle() * sim::kDegPerRad;
  return g;
}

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
  PositionGeometry g;
  position_observation_geometry(goal_center, goal_radius, keeper, seen_ball, dist_gtr, angle_gtr, g);
  v.observation[0] = g.alpha_gtr_deg;
  v.observation[1] = g.alpha_rtp_deg;
  v.observation[2] = g.alpha_rtb_deg;
  v.observation[3] = g.dist_gtr_mm;
  v.observation[4] = g.dist_rtb_mm;
  return v;
}

// Writes (alpha_GTR, alpha_RTP, alpha_RTB, dist_GTR, dist_RTB), clipped to Table II.
SPLKEEPER_LANE_INLINE void write_position_observation(const double (&values)[kPositionObservationSize], float* obs) {
  for (int i = 0; i < kPositionObservationSize; ++i)
    obs[i] = std::clamp(static_cast<float>(values[i]), kPositionObservationLow[i], kPositionObservationHigh[i]);
}

// The ball the observation source `kSource` shows (field frame, mm): the true ball, or from
// perception state `p` the last percept or the ball model's estimate.
template <int kSource>
SPLKEEPER_LANE_INLINE sim::Vec2 seen_ball(sim::Vec2 ball, const sim::PerceptionState& p) {
  if constexpr (kSource == static_cast<int>(ObservationSource::kPercept)) return p.memory.last_percept;
  else if constexpr (kSource == static_cast<int>(ObservationSource::kTrue)) return ball;
  else return {p.model.x, p.model.y};
}

// Calls f with std::integral_constant<int, source> for a config's observation source.
template <class F>
void with_observation_source(int source, F&& f) {
  using Source = ObservationSource;
  switch (static_cast<Source>(source)) {
    case Source::kPercept: f(std::integral_constant<int, static_cast<int>(Source::kPercept)>{}); return;
    case Source::kTrue: f(std::integral_constant<int, static_cast<int>(Source::kTrue)>{}); return;
    case Source::kEstimate: break;
  }
  f(std::integral_constant<int, static_cast<int>(Source::kEstimate)>{});
}

// Command i of `levels` evenly spaced ones from low to high.
inline double command_level(double low, double high, int levels, int i) {
  const double f = static_cast<double>(i) / (levels - 1);
  return low + f * (high - low);
}

// Walk command (robot frame: mm/s, mm/s, rad/s) of per-axis action levels.
inline sim::WalkVelocity position_command(const PositionConfig& c, const int levels[kPositionAxes]) {
  const int n = c.velocity_levels;
  return {command_level(c.vx_min_mm_s, c.vx_max_mm_s, n, levels[0]),
          command_level(c.vy_min_mm_s, c.vy_max_mm_s, n, levels[1]),
          command_level(c.vtheta_min_deg_s, c.vtheta_max_deg_s, n, levels[2]) * sim::kRadPerDeg};
}

// Splits a joint action index into per-axis levels (Vx major, Vtheta minor).
inline void split_joint_action(int velocity_levels, int joint, int levels[kPositionAxes]) {
  const int n = velocity_levels;
  levels[2] = joint % n;
  levels[1] = (joint / n) % n;
  levels[0] = joint / (n * n);
}

// The per-axis levels of an action: one joint index, or one level per axis.
inline void action_levels(const PositionConfig& c, bool joint_action, const std::int32_t* action,
                          int levels[kPositionAxes]) {
  if (joint_action) split_joint_action(c.velocity_levels, action[0], levels);
  else for (int i = 0; i < kPositionAxes; ++i) levels[i] = action[i];
}

// What a step of the positioning task reports besides the reward.
struct PositionStepInfo {
  PositionReward reward{};
  Outcome outcome = Outcome::kNone;  // kGoal when the ball went in, kWide when it left the field
  bool ball_touched = false;         // the keeper has touched the ball this episode
  double dist_gtb_mm = 0.0;          // true ball distance from the goal centre
};

class PositionLanes;

class PositionTask {
 public:
  static constexpr int kObservationSize = kPositionObservationSize;
  // The batch env keeps the scenes whose steps are plain walks in these lanes.
  using SceneLanes = PositionLanes;

  PositionTask(const sim::SceneConfig& scene_config, const PositionConfig& config, bool joint_action)
      : config_(config), scene_(scene_config), joint_action_(joint_action) {
    frames_per_decision_ = scene_.frames_for(config_.decision_period_s);
  }

  const PositionConfig& config() const { return config_; }
  sim::Scene& scene() { return scene_; }
  const sim::Scene& scene() const { return scene_; }
  void seed(std::uint64_t seed, std::uint64_t stream) { scene_.seed(seed, stream); }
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

  // Splits a joint action index into per-axis levels (Vx major, Vtheta minor).
  void split_joint(int joint, int levels[kPositionAxes]) const {
    split_joint_action(config_.velocity_levels, joint, levels);
  }

  // Samples a new episode and writes the first observation.
  void reset(float* obs) {
    sim::Rng& rng = scene_.rng();
    const sim::Field& field = scene_.field();
    const sim::FieldParams& fp = field.params;
    const sim::Vec2 goal = field.goal_center();
    const double r = scene_.config().ball.radius_mm;
    sim::Vec2 ball;
    sim::Pose2 keeper;
    for (int attempt = 0;; ++attempt) {
      const double distance = rng.uniform(config_.ball_distance_min_mm, config_.ball_distance_max_mm);
      const double angle = rng.uniform(-config_.ball_angle_max_deg, config_.ball_angle_max_deg) * sim::kRadPerDeg;
      ball = goal + sim::Vec2{std::cos(angle), std::sin(angle)} * distance;
      keeper.position = {rng.uniform(field.goal_line_x(), field.goal_line_x() + fp.goal_area_depth_mm),
                         rng.uniform(-0.5 * fp.goal_area_width_mm, 0.5 * fp.goal_area_width_mm)};
      keeper.theta = rng.uniform(-config_.keeper_heading_max_deg, config_.keeper_heading_max_deg) * sim::kRadPerDeg;
      const bool in_field = ball.x > field.goal_line_x() + r && std::abs(ball.y) < 0.5 * fp.width_mm - r;
      const sim::Footprint& feet = scene_.keeper().motions().standing();
      const double clearance = feet.half_width_mm + feet.half_depth_mm + r;
      if ((in_field && (ball - keeper.position).norm() > clearance) || attempt >= 32) break;
    }
    scene_.place({ball, {0.0, 0.0}}, keeper);
    if (config_.ball_rolling) {
      const sim::Vec2 target{field.goal_line_x(),
                             rng.uniform(-config_.shot_target_half_width_mm, config_.shot_target_half_width_mm)};
      const sim::Vec2 d = target - ball;
      scene_.kick(d * (rng.uniform(config_.ball_speed_min_mm_s, config_.ball_speed_max_mm_s) / std::max(d.norm(), 1e-9)));
    }
    start_dist_gtb_mm_ = (ball - goal).norm();
    info_ = {};
    info_.dist_gtb_mm = start_dist_gtb_mm_;
    observe(obs);
  }

  int frames_per_decision() const { return frames_per_decision_; }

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
  sim::Vec2 seen_ball() const {
    sim::Vec2 seen;
    with_observation_source(config_.observation_source, [&](auto source) {
      seen = tasks::seen_ball<decltype(source)::value>(scene_.ball().position, scene_.perception().state());
    });
    return seen;
  }

  PositionStepValues step_values() const {
    return position_step_values(scene_.field().goal_center(), goal_radius(), config_.angle_factor_deg,
                                scene_.keeper().pose(), scene_.ball().position, seen_ball());
  }

  void record_step(const PositionStepValues& v, std::uint32_t events) {
    info_.reward = v.reward;
    info_.ball_touched = scene_.ball_touched_keeper();
    info_.dist_gtb_mm = v.dist_gtb_mm;
    info_.outcome = (events & sim::kEventBallInGoal) ? Outcome::kGoal
                    : (events & sim::kEventBallOut)  ? Outcome::kWide
                                                     : Outcome::kNone;
  }

  PositionConfig config_;
  sim::Scene scene_;
  bool joint_action_;
  int frames_per_decision_ = 6;
  double start_dist_gtb_mm_ = 0.0;
  PositionStepInfo info_;
};

}  // namespace splkeeper::tasks
