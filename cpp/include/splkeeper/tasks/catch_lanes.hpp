// The Catch batch env's SIMD lanes.
//
// Most catching steps are one camera frame in which the keeper stands and the ball rolls free
// of the keeper and the goal (Scene::keeper_stands_still, sim::free_roll_frame). A scene in that
// state lives in structure-of-arrays lanes across steps: the lanes, not the scene, hold its
// ball, clocks, perception and RNG, so that such a step touches no scene. A step runs lane loops
// over the whole batch (see lanes.hpp): `roll` finds each lane's frame and whether it is a free
// roll; once the batch env has marked the lanes that step here, `draw_noise` draws their percept
// noise, and `perceive` commits the roll, runs the perception frame and writes the observation.
// Every other step (a block, a possible contact, the end of an episode, a reset) hands the
// scene its state back (`release`) and is stepped by the task itself; the scene then returns to
// the lanes (`adopt`). Each scene sees the operations of its own step in its own order, so a
// batch gives a single env's bits.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "splkeeper/sim/lanes.hpp"
#include "splkeeper/sim/perception_lanes.hpp"
#include "splkeeper/sim/rng_lanes.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/tasks/catch.hpp"

namespace splkeeper::tasks {

class CatchLanes {
 public:
  // What the lane loops need besides the lanes: the same for every task of a batch.
  struct Constants {
    sim::FreeRollConstants roll;
    sim::CameraFrameConstants camera;
    double catching_threshold_mm;
    int observation_source, previous_position;
    int reward;  // CatchReward
  };

  // Room for n lanes, for tasks built like `task`.
  void resize(int n, const CatchTask& task) {
    const sim::Scene& scene = task.scene();
    const CatchConfig& config = task.config();
    constants_.emplace(Constants{scene.free_roll_constants(), scene.perception().constants(),
                                 config.catching_threshold_mm, config.observation_source, config.previous_position,
                                 config.reward});
    perception_.resize(n);
    rng_.resize(n);
    for (std::vector<double>* column : columns()) column->resize(static_cast<std::size_t>(n));
    held_.resize(static_cast<std::size_t>(n));
    scratch_observations_.resize(static_cast<std::size_t>(n) * kCatchObservationSize);
  }

  // Takes the state of a task's scene into lane i when its steps can run here (one frame per
  // decision, the keeper standing still, no block yet); returns whether it did.
  bool adopt(int i, const CatchTask& task) {
    const sim::Scene& scene = task.scene();
    if (task.frames_per_decision() != 1 || task.blocked() || !scene.keeper_stands_still()) return false;
    const sim::Scene::FreeRollState s = scene.free_roll_state();
    bx_[i] = s.ball.position.x;
    by_[i] = s.ball.position.y;
    bvx_[i] = s.ball.velocity.x;
    bvy_[i] = s.ball.velocity.y;
    time_[i] = s.time_s;
    motion_time_[i] = s.keeper_motion_time_s;
    perception_.load(i, scene.perception().state());
    rng_.load(i, scene.rng());
    stepped_[i] = 0.0;
    // The keeper's part of the perception input stays as it is while the keeper stands.
    const sim::RobotFrame& keeper = scene.keeper().frame();
    perception_.set_input(i, {s.ball.position.x, s.ball.position.y, keeper.origin.x, keeper.origin.y, keeper.cos_theta,
                              keeper.sin_theta, scene.perception().tan_lateral(false), 0.0, 0.0});
    return true;
  }

  // Writes lane i's state back into the task's scene, and the last step's info into the task.
  void release(int i, CatchTask& task) const {
    sim::Scene& scene = task.scene();
    scene.set_free_roll_state({{{bx_[i], by_[i]}, {bvx_[i], bvy_[i]}}, time_[i], motion_time_[i]});
    perception_.store(i, scene.perception().state());
    rng_.store(i, scene.rng());
    if (stepped_[i] != 0.0) task.begin_step(last_possible_[i] != 0.0);
  }

  // A batch env's step, for lanes [0, n): `prepare` before it marks the lanes that step here,
  // `run` after (the actions are a free roll's to take: see `steps`).
  void prepare(int n, const std::int32_t* /*actions*/, int /*width*/, sim::LaneIsa isa = sim::LaneIsa::kAvx512) {
    roll(n, isa);
  }
  void run(int n, float* observations, sim::LaneIsa isa = sim::LaneIsa::kAvx512) {
    draw_noise(n, isa);
    perceive(n, observations, isa);
  }

  // The frames between the kick and the first decision (CatchTask::warm_up_frames) of m tasks
  // just past CatchTask::start_episode, task j's scene in lane j; these lanes hold no scene
  // before or after. Each frame that is a free roll runs here; from its first other frame on, a
  // scene steps on its own.
  void warm_up(CatchTask* const* tasks, int m, sim::LaneIsa isa = sim::LaneIsa::kAvx512) {
    if (m == 0) return;
    const int frames = tasks[0]->warm_up_frames();
    for (int j = 0; j < m; ++j) held_[j] = adopt(j, *tasks[j]);
    for (int f = 0; f < frames; ++f) {
      roll(m, isa);
      for (int j = 0; j < m; ++j) {
        const bool free = held_[j] && free_[j] != 0.0;
        set_stepping(j, free);
        if (held_[j] && !free) {
          release(j, *tasks[j]);
          held_[j] = 0;
        }
      }
      draw_noise(m, isa);
      perceive(m, scratch_observations_.data(), isa);
      for (int j = 0; j < m; ++j) {
        if (!held_[j]) tasks[j]->scene().step_frames(1);
      }
    }
    for (int j = 0; j < m; ++j) {
      if (held_[j]) release(j, *tasks[j]);
    }
  }

  // Lanes [0, n): the next frame of each as a free roll (kept aside until `perceive`), whether it
  // is one, the catching possibility before it, and whether the ball passes the keeper in it.
  void roll(int n, sim::LaneIsa isa = sim::LaneIsa::kAvx512) {
    const Columns c = pointers();
    const Constants& k = *constants_;
    sim::run_lane_loop(isa, [&]() SPLKEEPER_LANE_LAMBDA { roll_body(k, c, n); });
  }

  // Whether lane i's step with this action runs here: a stand through a free roll.
  bool steps(int i, const std::int32_t* action) const { return free_[i] != 0.0 && action[0] == kActionStand; }
  // Marks whether lane i steps here this step (every lane, each step, before `draw_noise`).
  void set_stepping(int i, bool stepping) { stepping_[i] = stepping ? 1.0 : 0.0; }
  // Draws the percept noise of the frames of the lanes in [0, n) that step here, from the RNG
  // each holds for its scene, as `Perception::draw_percept_noise` does.
  void draw_noise(int n, sim::LaneIsa isa = sim::LaneIsa::kAvx512) {
    if (constants_->camera.noise_scale == 0.0) return;  // exact percepts: the noise stays zero
    const sim::PerceptionLanes::Columns p = perception_.pointers();
    rng_.normal_pairs(n, stepping_.data(), p.n1, p.n2, isa);
  }

  // Lanes [0, n): commits each lane's roll, runs its perception frame and writes its
  // observation to row i of `observations`. Lanes that do not step here compute numbers that
  // mean nothing: the batch env releases them before and adopts them again after.
  void perceive(int n, float* observations, sim::LaneIsa isa = sim::LaneIsa::kAvx512) {
    const Columns c = pointers();
    const Constants& k = *constants_;
    with_observation_choice(k.observation_source, k.previous_position, [&](auto source, auto previous) {
      constexpr int kSource = decltype(source)::value, kPrevious = decltype(previous)::value;
      sim::run_lane_loop(isa, [&]() SPLKEEPER_LANE_LAMBDA { perceive_body<kSource, kPrevious>(k, c, n, observations); });
    });
  }

  // After `perceive`: 1 for each lane whose step ran here and whose episode goes on, with its
  // reward (standing's); the lane keeps the step's catching possibility for the task's info,
  // which it gets on release.
  const double* going_on() const { return going_.data(); }
  const double* rewards() const { return reward_.data(); }
  // A lane's step can end here otherwise: the frame ended the episode or the ball passed the
  // keeper. Then the scene gets its state back, the task ends the step itself (`finish_ended`
  // returns its reward), and the lane no longer holds the scene.
  static constexpr bool kStepsCanEnd = true;
  double finish_ended(int i, CatchTask& task, float* obs, bool* terminated) const {
    release(i, task);
    task.begin_step(possible_[i] != 0.0);
    return task.finish_stand(static_cast<std::uint32_t>(events_[i]), obs, terminated);
  }

 private:
  struct Columns {
    double *bx, *by, *bvx, *bvy, *time, *motion_time;
    double *nvx, *nvy, *free, *possible, *events, *passed;
    double *stepping, *going, *reward, *last_possible, *stepped;
    sim::PerceptionLanes::Columns perception;
  };

  // The loops the compiler vectorises: lanes never alias one another. The columns come by value,
  // so that the compiler sees that no lane's store moves a column.
  SPLKEEPER_LANE_INLINE static void roll_body(const Constants& k, const Columns c, int n) {
    const sim::FreeRollConstants roll = k.roll;
    const double threshold = k.catching_threshold_mm;
    // The rolled ball's position goes to the perception input, the frame's true ball.
    double* const nx = c.perception.bx;
    double* const ny = c.perception.by;
    const double *const kx = c.perception.kx, *const ky = c.perception.ky;
    const double *const kc = c.perception.kc, *const ks = c.perception.ks;
    SPLKEEPER_LANE_LOOP
    for (int i = 0; i < n; ++i) {
      const sim::RobotFrame keeper{{kx[i], ky[i]}, kc[i], ks[i]};
      sim::BallState next;
      c.free[i] = sim::free_roll_frame(roll, keeper, {{c.bx[i], c.by[i]}, {c.bvx[i], c.bvy[i]}}, next, c.events[i]);
      nx[i] = next.position.x, ny[i] = next.position.y, c.nvx[i] = next.velocity.x, c.nvy[i] = next.velocity.y;
      // catching_possibility of the ball the action sees, in the robot frame.
      const sim::Vec2 p = keeper.to_local({c.bx[i], c.by[i]});
      const sim::Vec2 v = keeper.direction_to_local({c.bvx[i], c.bvy[i]});
      double offset;
      const double reaches = sim::x_line_reach(roll.deceleration_mm_s2, p.x - 0.0, p.y, v.x, v.y, offset);
      c.possible[i] = reaches != 0.0 ? (std::abs(offset) <= threshold ? 1.0 : 0.0) : 0.0;
      c.passed[i] = keeper.to_local({nx[i], ny[i]}).x < 0.0 ? 1.0 : 0.0;
    }
  }

  template <int kSource, int kPrevious>
  SPLKEEPER_LANE_INLINE static void perceive_body(const Constants& k, const Columns c, int n, float* observations) {
    const sim::CameraFrameConstants camera = k.camera;
    const double frame_s = k.roll.frame_s, deceleration = k.roll.deceleration_mm_s2;
    const sim::PerceptionLanes::Columns p = c.perception;
    const double paper = CatchTask::paper_reward_scale(k.reward);
    SPLKEEPER_LANE_LOOP
    for (int i = 0; i < n; ++i) {
      const double going = c.stepping[i] * (c.events[i] == 0.0 ? 1.0 : 0.0) * (c.passed[i] == 0.0 ? 1.0 : 0.0);
      c.going[i] = going;
      c.reward[i] = CatchTask::stand_reward(paper, c.possible[i] != 0.0);
      c.last_possible[i] = going != 0.0 ? c.possible[i] : c.last_possible[i];
      c.stepped[i] = going != 0.0 ? 1.0 : c.stepped[i];
      // The sub-step's order: the keeper's motion clock, the ball, the scene's clock.
      c.motion_time[i] += frame_s;
      c.bx[i] = p.bx[i];
      c.by[i] = p.by[i];
      c.bvx[i] = c.nvx[i];
      c.bvy[i] = c.nvy[i];
      c.time[i] += frame_s;
      const auto model = sim::PerceptionLanes::model(p, i);
      const auto memory = sim::PerceptionLanes::memory(p, i);
      sim::perception_frame(camera, p.bx[i], p.by[i], p.kx[i], p.ky[i], p.kc[i], p.ks[i], p.tl[i], p.n1[i], p.n2[i],
                            model, memory);
      catch_observation<kSource, kPrevious>(
          deceleration, frame_s, sim::RobotFrame{{p.kx[i], p.ky[i]}, p.kc[i], p.ks[i]}, model.x, model.y, model.vx,
          model.vy, memory.previous_estimate_x, memory.previous_estimate_y, memory.last_percept_x,
          memory.last_percept_y, memory.previous_percept_x, memory.previous_percept_y, memory.last_true_x,
          memory.last_true_y, memory.previous_true_x, memory.previous_true_y,
          observations + static_cast<std::ptrdiff_t>(i) * kCatchObservationSize);
    }
  }

  Columns pointers() {
    return {bx_.data(),       by_.data(),       bvx_.data(),    bvy_.data(),     time_.data(),
            motion_time_.data(), nvx_.data(),   nvy_.data(),    free_.data(),    possible_.data(),
            events_.data(),   passed_.data(),   stepping_.data(), going_.data(), reward_.data(),
            last_possible_.data(), stepped_.data(), perception_.pointers()};
  }
  std::vector<std::vector<double>*> columns() {
    return {&bx_,   &by_,       &bvx_,    &bvy_,   &time_,  &motion_time_, &nvx_,
            &nvy_,  &free_,     &possible_, &events_, &passed_, &stepping_, &going_, &reward_, &last_possible_,
            &stepped_};
  }

  std::optional<Constants> constants_;
  // The ball, the scene's clock and the keeper's motion clock (the scene's while in a lane).
  std::vector<double> bx_, by_, bvx_, bvy_, time_, motion_time_;
  // A frame in the making: the rolled ball's velocity (its position is the perception input),
  // whether the frame is a free roll, the catching possibility before it, its end's events (a
  // sum of SceneEvent flags) and whether the ball passed the keeper.
  std::vector<double> nvx_, nvy_, free_, possible_, events_, passed_;
  std::vector<double> stepping_;  // 1 where the lane steps here this step
  std::vector<double> going_, reward_;  // see going_on()
  // The catching possibility of the lane's last step, and 1 once it has stepped since adopted.
  std::vector<double> last_possible_, stepped_;
  // warm_up: which lanes hold their scenes, and the observations it has no use for.
  std::vector<std::uint8_t> held_;
  std::vector<float> scratch_observations_;
  // The ball model and the perception memory, and the frame's inputs; the scene's RNG.
  sim::PerceptionLanes perception_;
  sim::RngLanes rng_;
};

}  // namespace splkeeper::tasks
