// The Position batch env's SIMD lanes.
//
// Most positioning steps are plain walks (Scene::walk_only_ahead): the ball rests away from the
// goal and out of the keeper's reach, and the keeper walks with small turns. A scene that can
// take such steps lives in structure-of-arrays lanes across steps: the lanes, not the scene, hold
// its walk, clock, perception and RNG. A step runs over the whole batch (see lanes.hpp):
// `prepare` sets each lane's walk command and finds whether its step is a plain walk; once the
// batch env has marked the lanes that step here, `run` steps their camera frames (percept noise,
// walk, perception, each in one loop over a block of lanes) and computes their rewards and
// observations. Every other step (a walk near the ball, a rolling ball, the end of an episode, a
// reset) hands the scene its state back (`release`) and is stepped by the task itself; the scene
// then returns to the lanes (`adopt`). Each scene sees the operations of its own step in its own
// order, so a batch gives a single env's bits.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <vector>

#include "splkeeper/sim/lanes.hpp"
#include "splkeeper/sim/perception_lanes.hpp"
#include "splkeeper/sim/rng_lanes.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/sim/walk_lanes.hpp"
#include "splkeeper/tasks/position.hpp"

namespace splkeeper::tasks {

class PositionLanes {
 public:
  // What the lane loops need besides the lanes: the same for every task of a batch.
  struct Constants {
    PositionConfig config;
    bool joint_action;
    int frames;  // camera frames per step
    sim::WalkLanes::Constants walk;
    sim::CameraFrameConstants camera;
    double keeper_reach_mm;
    sim::Vec2 goal_center;
    double goal_radius_mm;
  };

  // Room for n lanes, for tasks built like `task`.
  void resize(int n, const PositionTask& task) {
    const sim::Scene& scene = task.scene();
    const sim::CameraFrameConstants& camera = scene.perception().constants();
    constants_.emplace(Constants{task.config(),
                                 task.joint_action(),
                                 task.frames_per_decision(),
                                 {scene.keeper().params(), scene.frame_s(), scene.carpet_half_length_mm(),
                                  scene.carpet_half_width_mm(), camera.tan_lateral_standing, camera.tan_lateral_walking},
                                 camera,
                                 scene.keeper_reach_mm(),
                                 scene.field().goal_center(),
                                 task.goal_radius()});
    // Each axis's commands, clipped to the walking limits: Keeper::command's values, once.
    const PositionConfig& config = task.config();
    for (int axis = 0; axis < kPositionAxes; ++axis) commands_[axis].resize(config.velocity_levels);
    for (int level = 0; level < config.velocity_levels; ++level) {
      const int levels[kPositionAxes] = {level, level, level};
      const sim::WalkVelocity v = sim::clip_walk_command(scene.keeper().params(), position_command(config, levels));
      commands_[0][level] = v.x;
      commands_[1][level] = v.y;
      commands_[2][level] = v.theta;
    }
    walk_.resize(n);
    perception_.resize(n);
    rng_.resize(n);
    for (std::vector<double>* column : columns()) column->resize(static_cast<std::size_t>(n));
  }

  // Takes the state of a task's scene into lane i when plain walks may follow (the keeper can
  // walk, the ball rests in the field away from the goal); returns whether it did.
  bool adopt(int i, const PositionTask& task) {
    const sim::Scene& scene = task.scene();
    if (!scene.keeper().is_walking_capable() || !scene.ball_rests_away_from_goal() || scene.walk_only_events() != 0)
      return false;
    walk_.load(i, scene.walk_only_state());
    perception_.load(i, scene.perception().state());
    const sim::Vec2 ball = scene.ball().position;
    perception_.set_input(i, {ball.x, ball.y, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0});  // the keeper's part: each frame
    rng_.load(i, scene.rng());
    stepped_[i] = 0.0;
    return true;
  }

  // Writes lane i's state back into the task's scene, and the last step's info into the task.
  void release(int i, PositionTask& task) const {
    sim::Scene& scene = task.scene();
    sim::Scene::WalkOnlyState state = scene.walk_only_state();
    walk_.store(i, state);
    scene.set_walk_only_state(state);
    perception_.store(i, scene.perception().state());
    rng_.store(i, scene.rng());
    if (stepped_[i] != 0.0) task.record_step_from_scene();
  }

  // Lanes [0, n): the walk command of each lane's action (row i of `actions`, `width` numbers),
  // and whether the step is a plain walk. Actions of scenes outside the lanes are read too (they
  // are valid actions) and mean nothing.
  void prepare(int n, const std::int32_t* actions, int width, sim::LaneIsa isa = sim::LaneIsa::kAvx512) {
    const Constants& k = *constants_;
    for (int i = 0; i < n; ++i) {
      int levels[kPositionAxes];
      action_levels(k.config, k.joint_action, actions + static_cast<std::ptrdiff_t>(i) * width, levels);
      walk_.set_command(i, {commands_[0][levels[0]], commands_[1][levels[1]], commands_[2][levels[2]]});
    }
    const Columns c = pointers();
    sim::run_lane_loop(isa, [&]() SPLKEEPER_LANE_LAMBDA { plan_body(k, c, n); });
  }

  // Whether lane i's step runs here: a plain walk (its action was taken by `prepare`).
  bool steps(int i, const std::int32_t* /*action*/) const { return walk_only_[i] != 0.0; }
  // Marks whether lane i steps here this step (every lane, each step, before `run`).
  void set_stepping(int i, bool stepping) { stepping_[i] = stepping ? 1.0 : 0.0; }

  // Steps the lanes in [0, n) that step here: their frames, then their rewards and observations
  // (row i of `observations`). Lanes that do not step here compute numbers that mean nothing,
  // and write them to their rows too: the batch env releases them before, steps them on their
  // tasks after (which writes their rows again), and adopts them again.
  void run(int n, float* observations, sim::LaneIsa isa = sim::LaneIsa::kAvx512) {
    const Constants& k = *constants_;
    const sim::PerceptionLanes::Columns p = perception_.pointers();
    const bool noisy = k.camera.noise_scale != 0.0;  // exact percepts: the noise stays zero
    // Blocks small enough that their lanes stay in the L1 cache over the step's frames.
    for (int first = 0; first < n; first += kBlock) {
      const int count = std::min(kBlock, n - first);
      for (int f = 0; f < k.frames; ++f) {
        if (noisy) rng_.normal_pairs(first, first + count, stepping_.data(), p.n1, p.n2, isa);
        walk_.frame(k.walk, first, count, perception_.keeper_inputs(), isa);
        perception_.frame(k.camera, first, count, isa);
      }
    }
    const Columns c = pointers();
    with_observation_source(k.config.observation_source, [&](auto source) {
      constexpr int kSource = decltype(source)::value;
      sim::run_lane_loop(isa, [&]() SPLKEEPER_LANE_LAMBDA { values_body<kSource>(k, c, n, observations); });
    });
  }

  // After `run`: 1 for each lane whose step ran here and whose episode goes on, with its reward.
  // A plain walk never ends an episode, so that is every lane that stepped here.
  const double* going_on() const { return stepping_.data(); }
  const double* rewards() const { return reward_.data(); }
  static constexpr bool kStepsCanEnd = false;

 private:
  static constexpr int kBlock = 64;

  struct Columns {
    sim::WalkLanes::Columns walk;
    sim::PerceptionLanes::Columns perception;
    double *walk_only, *reward, *stepping, *stepped;
  };

  // Calls f with std::integral_constant<int, source> for a config's observation source.
  template <class F>
  static void with_observation_source(int source, F&& f) {
    switch (static_cast<ObservationSource>(source)) {
      case ObservationSource::kPercept: f(std::integral_constant<int, 1>{}); return;
      case ObservationSource::kTrue: f(std::integral_constant<int, 2>{}); return;
      case ObservationSource::kEstimate: break;
    }
    f(std::integral_constant<int, 0>{});
  }

  // The loops the compiler vectorises: lanes never alias one another. The columns come by value,
  // so that the compiler sees that no lane's store moves a column.
  SPLKEEPER_LANE_INLINE static void plan_body(const Constants& k, const Columns c, int n) {
    const double frame_s = k.walk.frame_s, reach = k.keeper_reach_mm;
    const int frames = k.frames;
    const sim::WalkLanes::Columns w = c.walk;
    const double *const bx = c.perception.bx, *const by = c.perception.by;
    SPLKEEPER_LANE_LOOP
    for (int i = 0; i < n; ++i) {
      const double distance = (sim::Vec2{bx[i], by[i]} - sim::Vec2{w.x[i], w.y[i]}).norm();
      c.walk_only[i] = sim::walk_only_at(frame_s, reach, frames, w.vx[i], w.vy[i], w.vtheta[i], w.cx[i], w.cy[i],
                                         w.ctheta[i], distance);
    }
  }

  // PositionTask::step_values of each lane: its keeper, the true ball and the ball it sees.
  template <int kSource>
  SPLKEEPER_LANE_INLINE static void values_body(const Constants& k, const Columns c, int n, float* observations) {
    const sim::Vec2 goal = k.goal_center;
    const double radius = k.goal_radius_mm, factor = k.config.angle_factor_deg;
    const sim::WalkLanes::Columns w = c.walk;
    const sim::PerceptionLanes::Columns p = c.perception;
    SPLKEEPER_LANE_LOOP
    for (int i = 0; i < n; ++i) {
      const sim::Vec2 ball{p.bx[i], p.by[i]};
      const sim::Vec2 seen = kSource == static_cast<int>(ObservationSource::kPercept) ? sim::Vec2{p.zx[i], p.zy[i]}
                             : kSource == static_cast<int>(ObservationSource::kTrue) ? ball
                                                                                       : sim::Vec2{p.x[i], p.y[i]};
      const PositionStepValues v =
          position_step_values(goal, radius, factor, sim::Pose2{{w.x[i], w.y[i]}, w.theta[i]}, ball, seen);
      c.reward[i] = v.reward.total;
      write_position_observation(v.observation, observations + static_cast<std::ptrdiff_t>(i) * kPositionObservationSize);
      c.stepped[i] = c.stepping[i] != 0.0 ? 1.0 : c.stepped[i];
    }
  }

  Columns pointers() {
    return {walk_.pointers(), perception_.pointers(), walk_only_.data(), reward_.data(), stepping_.data(),
            stepped_.data()};
  }
  std::vector<std::vector<double>*> columns() {
    return {&walk_only_, &reward_, &stepping_, &stepped_};
  }

  std::optional<Constants> constants_;
  std::vector<double> commands_[kPositionAxes];  // per axis and level, clipped (mm/s, mm/s, rad/s)
  // The keeper's walk and the scene's clock; the ball model, perception memory and the frames'
  // inputs (the true ball among them: it rests while its scene is here); the scene's RNG.
  sim::WalkLanes walk_;
  sim::PerceptionLanes perception_;
  sim::RngLanes rng_;
  // A step in the making: whether it is a plain walk, and its reward.
  std::vector<double> walk_only_, reward_;
  std::vector<double> stepping_;  // 1 where the lane steps here this step
  std::vector<double> stepped_;   // 1 once the lane has stepped since it was adopted
};

}  // namespace splkeeper::tasks
