// N scenes of one task stepped together over caller-owned contiguous arrays.
//
// Autoreset follows Gymnasium's next-step mode: the step after an episode ended resets that
// scene, ignores its action and returns the first observation with reward 0 and both end flags
// false. Scene i draws its numbers from the stream (seed, i), so env 0 of a batch and a single
// env with the same seed run identical episodes.
//
// A task with `SceneLanes` (Catch: CatchLanes, Position: PositionLanes) keeps the scenes whose
// next steps are simple in those lanes across steps and steps them there; the others, and every
// reset, run on the task. A lane holds its scene's state: `task(i)` writes it back first, so a
// caller always sees the scene as it is. A task without lanes steps scene by scene.
#pragma once

#include <cstdint>
#include <type_traits>
#include <vector>

#include "splkeeper/tasks/catch_lanes.hpp"
#include "splkeeper/tasks/common.hpp"
#include "splkeeper/tasks/position_lanes.hpp"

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
    elapsed_.assign(num_envs, 0);
    needs_reset_.assign(num_envs, 0);
    in_lanes_.assign(num_envs, 0);
    all_.resize(num_envs);
    for (int i = 0; i < num_envs; ++i) all_[i] = i;
    if (num_envs == 0) return;
    tasks_.reserve(num_envs);
    // Copies of one task share its immutable parts (the motion table), which then stay in cache.
    tasks_.emplace_back(task_args...);
    for (int i = 1; i < num_envs; ++i) tasks_.push_back(tasks_[0]);
    if constexpr (kHasSceneLanes) scene_lanes_.resize(num_envs, tasks_[0]);
    if constexpr (kWarmUpInLanes) warm_up_lanes_.resize(num_envs, tasks_[0]);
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
    for (int i = 0; i < num_envs(); ++i) {
      leave_lanes(i);  // a lane holds its scene's generator
      tasks_[i].seed(seed, static_cast<std::uint64_t>(i));
      if (!needs_reset_[i]) enter_lanes(i);
    }
  }

  // Starts a new episode in every scene.
  void reset(float* observations) { reset_scenes(all_, observations); }

  // Steps every scene once; `actions` is (N x action_width).
  void step(const std::int32_t* actions, const BatchOutput& out) {
    if constexpr (kHasSceneLanes) step_with_scene_lanes(actions, out);
    else step_on_tasks(all_, actions, out);
  }

 private:
  struct NoSceneLanes {};
  // T::SceneLanes, or NoSceneLanes for a task without.
  template <class T, class = void>
  struct SceneLanesOf {
    using type = NoSceneLanes;
  };
  template <class T>
  struct SceneLanesOf<T, std::void_t<typename T::SceneLanes>> {
    using type = typename T::SceneLanes;
  };
  using SceneLanes = typename SceneLanesOf<Task>::type;
  static constexpr bool kHasSceneLanes = !std::is_same_v<SceneLanes, NoSceneLanes>;
  template <class T>
  static constexpr auto warm_up_in_lanes(int) -> decltype(T::kWarmUpFramesInLanes, bool()) {
    return T::kWarmUpFramesInLanes;
  }
  template <class T>
  static constexpr bool warm_up_in_lanes(long) { return false; }
  // Tasks whose episodes start with camera frames (CatchTask::start_episode) run them in lanes.
  static constexpr bool kWarmUpInLanes = kHasSceneLanes && warm_up_in_lanes<Task>(0);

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

  // One step of a task with SceneLanes: the lanes find whose steps they take, the others leave
  // the lanes; the lanes step, then the others (step_on_tasks).
  void step_with_scene_lanes(const std::int32_t* actions, const BatchOutput& out) {
    const int n = num_envs(), width = action_width();
    scene_lanes_.prepare(n, actions, width);
    on_tasks_.clear();
    for (int i = 0; i < n; ++i) {
      const bool stepping =
          !needs_reset_[i] && in_lanes_[i] && scene_lanes_.steps(i, actions + static_cast<std::size_t>(i) * width);
      scene_lanes_.set_stepping(i, stepping);
      if (stepping) continue;
      leave_lanes(i);
      on_tasks_.push_back(i);
    }
    scene_lanes_.run(n, out.observations);
    finish_lane_steps(n, out);
    if constexpr (SceneLanes::kStepsCanEnd) {
      const double* going_on = scene_lanes_.going_on();
      for (int i = 0; i < n; ++i) {
        if (!in_lanes_[i] || going_on[i] != 0.0) continue;
        bool terminated = false;
        const double reward = scene_lanes_.finish_ended(
            i, tasks_[i], out.observations + static_cast<std::size_t>(i) * obs_size_, &terminated);
        in_lanes_[i] = 0;
        finish_one(i, reward, terminated, out);
      }
    }
    step_on_tasks(on_tasks_, actions, out);
  }

  // Steps the scenes `ids` on their tasks, each then back in the lanes if it can be; those whose
  // episode has ended start a new one instead.
  void step_on_tasks(const std::vector<int>& ids, const std::int32_t* actions, const BatchOutput& out) {
    const int width = action_width();
    resetting_.clear();
    for (const int i : ids) {
      if (needs_reset_[i]) {
        resetting_.push_back(i);
        continue;
      }
      bool terminated = false;
      const double reward = tasks_[i].step(actions + static_cast<std::size_t>(i) * width,
                                           out.observations + static_cast<std::size_t>(i) * obs_size_, &terminated);
      finish_one(i, reward, terminated, out);
      if (!needs_reset_[i]) enter_lanes(i);
    }
    reset_scenes(resetting_, out.observations);
    for (const int i : resetting_) reset_outputs(i, out);
  }

  // Starts new episodes in the scenes `ids`, each then back in the lanes if it can be. The
  // frames between a task's kick and its first decision run in lanes too (kWarmUpInLanes).
  void reset_scenes(const std::vector<int>& ids, float* observations) {
    if constexpr (kWarmUpInLanes) {
      starting_.clear();
      for (const int i : ids) {
        leave_lanes(i);
        tasks_[i].start_episode();
        starting_.push_back(&tasks_[i]);
      }
      warm_up_lanes_.warm_up(starting_.data(), static_cast<int>(starting_.size()));
      for (const int i : ids) tasks_[i].finish_reset(observations + static_cast<std::size_t>(i) * obs_size_);
    } else {
      for (const int i : ids) {
        leave_lanes(i);
        tasks_[i].reset(observations + static_cast<std::size_t>(i) * obs_size_);
      }
    }
    for (const int i : ids) {
      elapsed_[i] = 0;
      needs_reset_[i] = 0;
      enter_lanes(i);
    }
  }

  // finish_one for every lane whose step ran in the lanes and whose episode goes on, in one loop.
  // The other scenes' outputs are written after, by their own ends of step.
  void finish_lane_steps(int n, const BatchOutput& out) {
    const Ends ends{scene_lanes_.going_on(), scene_lanes_.rewards(), elapsed_.data(), needs_reset_.data(),
                    out.rewards,            out.terminated,         out.truncated,    out.outcomes};
    const int max_steps = max_episode_steps_;
    sim::run_lane_loop(sim::LaneIsa::kAvx512, [&]() SPLKEEPER_LANE_LAMBDA { finish_lanes_body(ends, n, max_steps); });
  }
  struct Ends {
    const double *going_on, *rewards;
    int* elapsed;
    std::uint8_t* needs_reset;
    double* out_rewards;
    bool *out_terminated, *out_truncated;
    std::int32_t* out_outcomes;
  };
  // The arrays come by value: byte stores may alias anything the loop reads through memory.
  SPLKEEPER_LANE_INLINE static void finish_lanes_body(const Ends e, const int n, const int max_steps) {
    SPLKEEPER_LANE_LOOP
    for (int i = 0; i < n; ++i) {
      const bool going = e.going_on[i] != 0.0;
      const int steps = e.elapsed[i] + (going ? 1 : 0);
      const bool truncated = max_steps > 0 && steps >= max_steps;
      e.out_rewards[i] = e.rewards[i];
      e.out_terminated[i] = false;
      e.out_truncated[i] = truncated;
      e.out_outcomes[i] = static_cast<std::int32_t>(Outcome::kNone);
      e.elapsed[i] = steps;
      e.needs_reset[i] = going ? static_cast<std::uint8_t>(truncated) : e.needs_reset[i];
    }
  }

  // What a step that resets scene i reports besides its first observation.
  void reset_outputs(int i, const BatchOutput& out) {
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
  SceneLanes scene_lanes_;
  std::vector<std::uint8_t> in_lanes_;
  std::vector<int> on_tasks_, resetting_;
  // Resets: lanes for the frames before the first decision (kWarmUpInLanes), the tasks starting
  // episodes, and every scene's index.
  std::conditional_t<kWarmUpInLanes, SceneLanes, NoSceneLanes> warm_up_lanes_;
  std::vector<Task*> starting_;
  std::vector<int> all_;
  int obs_size_;
  int max_episode_steps_;
};

}  // namespace splkeeper::tasks
