// What the batch envs' lanes of every situation share (free_roll_lanes.hpp: the ball rolls free
// while the keeper stands; walk_lanes.hpp: the keeper walks while the ball rests). A scene whose
// next steps are that simple lives in structure-of-arrays lanes across steps, which hold its
// state. A batch step: `prepare` finds whose step stays in its situation; after the batch env
// marks them (`set_stepping`), `run` steps them in lane loops (lanes.hpp). Other steps hand the
// scene back (`release`), step on the task, and `adopt` it again; each scene sees its own step's
// operations in its own order, so a batch gives a single env's bits. A task plugs in with hooks
// (e.g. CatchFreeRollHooks): its lane state (with `visit_fields`), reward and observation.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "splkeeper/sim/lanes.hpp"
#include "splkeeper/sim/perception_lanes.hpp"
#include "splkeeper/sim/rng_lanes.hpp"
#include "splkeeper/sim/scene.hpp"

namespace splkeeper::sim {

// Scene::substep of a frame without contacts, in the scene's order: the keeper (its motion
// clock, then `walk`: its walk and the carpet's bounds), then `roll`: the ball, then the clock.
template <class Walk, class Roll>
SPLKEEPER_LANE_INLINE void quiet_substep(double dt, double& motion_time_s, double& time_s, Walk&& walk, Roll&& roll) {
  motion_time_s += dt;
  walk();
  roll();
  time_s += dt;
}

// What the lanes of every situation hold: the situation's own state (`SceneState`, which
// Scene::set_lane_state takes back) and constants, the task's hooks and lane state, perception
// (with the next frame's inputs), the generators, which lanes step here, their rewards, and which
// have stepped since they were adopted.
template <class Hooks, class SceneState, class SituationConstants>
class SituationLanes {
 public:
  using Task = typename Hooks::Task;
  using Lane = typename Hooks::Lane;
  // What the lane loops need besides the lanes: the same for every task of a batch.
  struct Constants {
    SituationConstants situation;
    CameraFrameConstants camera;
    typename Hooks::Constants task;
  };

  // Marks whether lane i steps here this step (every lane, each step, before `run`).
  void set_stepping(int i, bool stepping) { stepping_[i] = stepping ? 1.0 : 0.0; }
  const double* rewards() const { return reward_.data(); }

  // Writes lane i's state back into the task's scene, and the last step's info into the task.
  void release(int i, Task& task) const {
    task.scene().set_lane_state(state_.at(i));
    perception_.store(i, task.scene().perception().state(), task.scene().perception().constants());
    rng_.store(i, task.scene().rng());
    if (stepped_[i] != 0.0) Hooks::released(task, task_.at(i));
  }

 protected:
  using State = LaneColumns<SceneState>;
  using TaskLanes = LaneColumns<Lane>;
  using Input = PerceptionLanes::Input;

  // Room for n lanes, for tasks built like `task`.
  void resize(int n, const Task& task, const SituationConstants& situation) {
    hooks_.emplace(task);
    constants_.emplace(Constants{situation, task.scene().perception().constants(), hooks_->constants()});
    state_.resize(n);
    perception_.resize(n);
    rng_.resize(n);
    task_.resize(n);
    for (std::vector<double>* column : {&stepping_, &reward_, &stepped_}) column->resize(static_cast<std::size_t>(n));
  }
  // A scene's situation state, its perception with its next frame's input, its generator and a
  // fresh task lane into lane i.
  void load(int i, const Scene& scene, const SceneState& s, const CameraFrameInput& input) {
    state_.load(i, s);
    perception_.load(i, scene.perception().state(), scene.perception().constants());
    perception_.set_input(i, input);
    rng_.load(i, scene.rng());
    task_.load(i, Lane{});
    stepped_[i] = 0.0;
  }

  // The percept noise of the next frame of the lanes in [first, end) that step here, from the
  // generator each holds for its scene, as `Perception::draw_percept_noise` draws it.
  void draw_noise(const CameraFrameConstants& camera, int first, int end, LaneIsa isa) {
    if (camera.noise_scale == 0.0) return;  // exact percepts: the noise stays zero
    rng_.normal_pairs(first, end, stepping_.data(), perception_.input(&CameraFrameInput::n1),
                      perception_.input(&CameraFrameInput::n2), isa);
  }

  // The raw pointers every situation's loops use.
  struct Shared {
    PerceptionLanes::Columns perception;
    typename TaskLanes::Pointers task;
    double *stepping, *reward, *stepped;
  };
  Shared shared() { return {perception_.pointers(), task_.pointers(), stepping_.data(), reward_.data(), stepped_.data()}; }

  std::optional<Hooks> hooks_;
  std::optional<Constants> constants_;
  State state_;  // the scene's while in a lane
  PerceptionLanes perception_;
  RngLanes rng_;
  TaskLanes task_;
  std::vector<double> stepping_, reward_, stepped_;
};

}  // namespace splkeeper::sim
