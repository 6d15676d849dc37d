// N scenes of one task stepped together over caller-owned contiguous arrays.
//
// Autoreset follows Gymnasium's next-step mode: the step after an episode ended resets that
// scene, ignores its action and returns the first observation with reward 0 and both end flags
// false. Scene i draws its numbers from the stream (seed, i), so env 0 of a batch and a single
// env with the same seed run identical episodes.
//
// A task that splits its step around its camera frames (`kFramesInLanes`: begin_step,
// frames_this_step, and finish_step with its batch form finish_steps; every step has the same
// number of frames) is stepped frame by frame across blocks of scenes: each frame runs the
// block's physics (plain walks in SIMD lanes, the rest scene by scene), then its perception in
// SIMD lanes; the steps end in lanes too. Each scene sees the same operations in the same order
// as alone, so the bits are a single env's.
//
// A task with `SceneLanes` (Catch: CatchLanes) keeps the scenes whose next steps are simple in
// those lanes across steps and steps them there; the others, and every reset, run on the task.
// A lane holds its scene's state: `task(i)` writes it back first, so a caller always sees the
// scene as it is.
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "splkeeper/sim/perception_lanes.hpp"
#include "splkeeper/sim/walk_lanes.hpp"
#include "splkeeper/tasks/catch_lanes.hpp"
#include "splkeeper/tasks/common.hpp"

namespace splkeeper::tasks {

// Caller-owned output arrays of one batch step (each of length N, obs N x obs_size).
struct BatchOutput {
  float* observations;       // (N x obs_size)
  double* rewards;           // (N)
  bool* terminated;          // (N)
  bool* truncated;           // (N)
  std::int32_t* outcomes;    // (N) Outcome of an episode that ended this step, else kNone
};

template <class Task>
class BatchEnv {
 public:
  template <class... TaskArgs>
  BatchEnv(int num_envs, int obs_size, int max_episode_steps, const TaskArgs&... task_args)
      : obs_size_(obs_size), max_episode_steps_(max_episode_steps) {
    tasks_.reserve(num_envs);
    for (int i = 0; i < num_envs; ++i) tasks_.emplace_back(task_args...);
    elapsed_.assign(num_envs, 0);
    needs_reset_.assign(num_envs, 0);
    in_lanes_.assign(num_envs, 0);
    if constexpr (kHasSceneLanes) {
      if (num_envs > 0) scene_lanes_.resize(num_envs, tasks_[0]);
    }
  }

  int num_envs() const { return static_cast<int>(tasks_.size()); }
  int obs_size() const { return obs_size_; }
  int action_width() const { return tasks_.empty() ? 1 : tasks_[0].action_width(); }
  // Task i with its scene up to date. The non-const form takes the scene out of the lanes, since
  // the caller may change it.
  Task& task(int i) {
    leave_lanes(i);
    return tasks_[i];
  }
  const Task& task(int i) const {
    if constexpr (kHasSceneLanes) {
      // Logically const: the scene gets the state its lane holds for it, and the lane keeps it.
      if (in_lanes_[i]) scene_lanes_.release(i, const_cast<Task&>(tasks_[i]));
    }
    return tasks_[i];
  }

  // Seeds scene i with the stream (seed, i).
  void seed(std::uint64_t seed) {
    for (int i = 0; i < num_envs(); ++i) tasks_[i].seed(seed, static_cast<std::uint64_t>(i));
  }

  // Starts a new episode in every scene.
  void reset(float* observations) {
    for (int i = 0; i < num_envs(); ++i) {
      leave_lanes(i);
      tasks_[i].reset(observations + static_cast<std::size_t>(i) * obs_size_);
      elapsed_[i] = 0;
      needs_reset_[i] = 0;
      enter_lanes(i);
    }
  }

  // Steps every scene once; `actions` is (N x action_width).
  void step(const std::int32_t* actions, const BatchOutput& out) {
    if constexpr (kHasSceneLanes) step_with_scene_lanes(actions, out);
    else if constexpr (frames_in_lanes<Task>(0)) step_in_lanes(actions, out);
    else step_one_by_one(actions, out);
  }

 private:
  template <class T>
  static constexpr auto has_scene_lanes(int) -> decltype(std::declval<typename T::SceneLanes&>(), bool()) {
    return true;
  }
  template <class T>
  static constexpr bool has_scene_lanes(long) { return false; }
  static constexpr bool kHasSceneLanes = has_scene_lanes<Task>(0);
  struct NoSceneLanes {};
  template <class T, bool kHas>
  struct SceneLanesOf {
    using type = NoSceneLanes;
  };
  template <class T>
  struct SceneLanesOf<T, true> {
    using type = typename T::SceneLanes;
  };

  // Scene i into its lane when its steps can run there, and back.
  void enter_lanes(int i) {
    if constexpr (kHasSceneLanes) in_lanes_[i] = scene_lanes_.adopt(i, tasks_[i]);
  }
  void leave_lanes(int i) {
    if constexpr (kHasSceneLanes) {
      if (in_lanes_[i]) scene_lanes_.release(i, tasks_[i]);
    }
    in_lanes_[i] = 0;
  }

  // One step of a task with SceneLanes: the lanes find whose steps they take (free rolls here),
  // the others leave the lanes; the lanes draw their noise and step, the others step on their
  // tasks and come back to the lanes if they can.
  void step_with_scene_lanes(const std::int32_t* actions, const BatchOutput& out) {
    const int n = num_envs(), width = action_width();
    scene_lanes_.roll(n);
    on_tasks_.clear();
    for (int i = 0; i < n; ++i) {
      const bool stepping =
          !needs_reset_[i] && in_lanes_[i] && scene_lanes_.steps(i, actions + static_cast<std::size_t>(i) * width);
      scene_lanes_.set_stepping(i, stepping);
      if (stepping) continue;
      leave_lanes(i);
      on_tasks_.push_back(i);
    }
    scene_lanes_.draw_noise(n);
    scene_lanes_.perceive(n, out.observations);
    for (int i = 0; i < n; ++i) {
      if (!in_lanes_[i]) continue;
      bool terminated = false, released = false;
      const double reward = scene_lanes_.finish(i, tasks_[i], out.observations + static_cast<std::size_t>(i) * obs_size_,
                                               &terminated, &released);
      if (released) in_lanes_[i] = 0;
      finish_one(i, reward, terminated, out);
    }
    for (const int i : on_tasks_) {
      if (needs_reset_[i]) {
        reset_one(i, out);
      } else {
        bool terminated = false;
        const double reward = tasks_[i].step(actions + static_cast<std::size_t>(i) * width,
                                             out.observations + static_cast<std::size_t>(i) * obs_size_, &terminated);
        finish_one(i, reward, terminated, out);
      }
      if (!needs_reset_[i]) enter_lanes(i);
    }
  }

  template <class T>
  static constexpr auto frames_in_lanes(int) -> decltype(T::kFramesInLanes, bool()) { return T::kFramesInLanes; }
  template <class T>
  static constexpr bool frames_in_lanes(long) { return false; }

  void step_one_by_one(const std::int32_t* actions, const BatchOutput& out) {
    const int width = action_width();
    for (int i = 0; i < num_envs(); ++i) {
      if (needs_reset_[i]) {
        reset_one(i, out);
        continue;
      }
      bool terminated = false;
      const double reward = tasks_[i].step(actions + static_cast<std::size_t>(i) * width,
                                           out.observations + static_cast<std::size_t>(i) * obs_size_, &terminated);
      finish_one(i, reward, terminated, out);
    }
  }

  void step_in_lanes(const std::int32_t* actions, const BatchOutput& out) {
    const int width = action_width();
    active_.clear();
    for (int i = 0; i < num_envs(); ++i) {
      if (needs_reset_[i]) {
        reset_one(i, out);
        continue;
      }
      tasks_[i].begin_step(actions + static_cast<std::size_t>(i) * width);
      active_.push_back(i);
    }
    // Blocks of scenes small enough that a block's scenes and lanes stay in cache over its frames.
    const int total = static_cast<int>(active_.size());
    if (lanes_.size() < kLaneBlock) {
      lanes_.resize(kLaneBlock);
      walk_lanes_.resize(kLaneBlock);
    }
    for (int first = 0; first < total; first += kLaneBlock)
      step_block(active_.data() + first, std::min(kLaneBlock, total - first), out);
  }

  // One block: scenes whose frames are all walk-only (the usual case in positioning) first, their
  // walk in lanes too; the others with their full physics one scene at a time.
  void step_block(const int* block, int n, const BatchOutput& out) {
    int scenes[kLaneBlock];
    std::uint32_t events[kLaneBlock] = {};
    const int frames = tasks_[block[0]].frames_this_step();
    int walkers = 0, others = n;
    for (int l = 0; l < n; ++l) {
      const sim::Scene& scene = tasks_[block[l]].scene();
      if (scene.walk_only_ahead(frames)) scenes[walkers++] = block[l];
      else scenes[--others] = block[l];
    }
    for (int l = 0; l < n; ++l) lanes_.load(l, tasks_[scenes[l]].scene().perception().state());
    for (int l = 0; l < walkers; ++l) {
      const sim::Scene& scene = tasks_[scenes[l]].scene();
      walk_lanes_.load(l, scene.walk_only_state());
      lanes_.set_ball(l, scene.ball().position.x, scene.ball().position.y);
      events[l] = scene.walk_only_events();
    }
    const sim::Scene& first = tasks_[scenes[0]].scene();
    const sim::CameraFrameConstants& constants = first.perception().constants();
    const sim::WalkLanes::Constants walk{first.keeper().params(),          first.frame_s(),
                                         first.carpet_half_length_mm(),    first.carpet_half_width_mm(),
                                         constants.tan_lateral_standing,   constants.tan_lateral_walking};
    for (int f = 0; f < frames; ++f) {
      for (int l = 0; l < walkers; ++l) {
        sim::Scene& scene = tasks_[scenes[l]].scene();
        double n1, n2;
        scene.perception().draw_percept_noise(scene.rng(), &n1, &n2);
        lanes_.set_noise(l, n1, n2);
      }
      walk_lanes_.frame(walk, walkers, lanes_.keeper_inputs());
      for (int l = walkers; l < n; ++l) {
        sim::Scene& scene = tasks_[scenes[l]].scene();
        events[l] |= scene.physics_frame();
        lanes_.set_input(l, scene.perception_input());
      }
      lanes_.frame(constants, n);
    }
    for (int l = 0; l < walkers; ++l) {
      sim::Scene& scene = tasks_[scenes[l]].scene();
      sim::Scene::WalkOnlyState state = scene.walk_only_state();
      walk_lanes_.store(l, state);
      scene.set_walk_only_state(state);
    }
    Task* finishing[kLaneBlock] = {};
    float* observations[kLaneBlock] = {};
    bool terminated[kLaneBlock] = {};
    double rewards[kLaneBlock] = {};
    for (int l = 0; l < n; ++l) {
      const int i = scenes[l];
      lanes_.store(l, tasks_[i].scene().perception().state());
      finishing[l] = &tasks_[i];
      observations[l] = out.observations + static_cast<std::size_t>(i) * obs_size_;
    }
    Task::finish_steps(finishing, n, events, observations, terminated, rewards);
    for (int l = 0; l < n; ++l) finish_one(scenes[l], rewards[l], terminated[l], out);
  }

  void reset_one(int i, const BatchOutput& out) {
    tasks_[i].reset(out.observations + static_cast<std::size_t>(i) * obs_size_);
    elapsed_[i] = 0;
    needs_reset_[i] = 0;
    out.rewards[i] = 0.0;
    out.terminated[i] = out.truncated[i] = false;
    out.outcomes[i] = static_cast<std::int32_t>(Outcome::kNone);
  }

  void finish_one(int i, double reward, bool terminated, const BatchOutput& out) {
    out.rewards[i] = reward;
    const bool truncated = !terminated && max_episode_steps_ > 0 && ++elapsed_[i] >= max_episode_steps_;
    out.terminated[i] = terminated;
    out.truncated[i] = truncated;
    out.outcomes[i] = terminated ? static_cast<std::int32_t>(tasks_[i].last_info().outcome)
                                 : static_cast<std::int32_t>(Outcome::kNone);
    needs_reset_[i] = terminated || truncated;
  }

  std::vector<Task> tasks_;
  std::vector<int> elapsed_;
  std::vector<std::uint8_t> needs_reset_;
  // Tasks with SceneLanes: which scenes their lanes hold, and the scenes a step runs on the tasks.
  typename SceneLanesOf<Task, kHasSceneLanes>::type scene_lanes_;
  std::vector<std::uint8_t> in_lanes_;
  std::vector<int> on_tasks_;
  // Frame-by-frame stepping: the scenes stepped this step, and a block's walks and perception.
  static constexpr int kLaneBlock = 32;
  std::vector<int> active_;
  sim::PerceptionLanes lanes_;
  sim::WalkLanes walk_lanes_;
  int obs_size_;
  int max_episode_steps_;
};

}  // namespace splkeeper::tasks
