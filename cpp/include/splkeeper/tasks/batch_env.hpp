// N scenes of one task stepped together over caller-owned contiguous arrays.
//
// Autoreset follows Gymnasium's next-step mode: the step after an episode ended resets that
// scene, ignores its action and returns the first observation with reward 0 and both end flags
// false. Scene i draws its numbers from the stream (seed, i), so env 0 of a batch and a single
// env with the same seed run identical episodes.
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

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
    active_.assign(num_envs, 0);
  }

  int num_envs() const { return static_cast<int>(tasks_.size()); }
  int obs_size() const { return obs_size_; }
  int action_width() const { return tasks_.empty() ? 1 : tasks_[0].action_width(); }
  Task& task(int i) { return tasks_[i]; }
  const Task& task(int i) const { return tasks_[i]; }

  // Seeds scene i with the stream (seed, i).
  void seed(std::uint64_t seed) {
    for (int i = 0; i < num_envs(); ++i) tasks_[i].seed(seed, static_cast<std::uint64_t>(i));
  }

  // Starts a new episode in every scene.
  void reset(float* observations) {
    for (int i = 0; i < num_envs(); ++i) {
      tasks_[i].reset(observations + static_cast<std::size_t>(i) * obs_size_);
      elapsed_[i] = 0;
      needs_reset_[i] = 0;
    }
  }

  // Steps every scene once; `actions` is (N x action_width).
  void step(const std::int32_t* actions, const BatchOutput& out) {
    const int width = action_width();
    if constexpr (has_phased_step<Task>::value) {
      // Frame f of every scene before frame f + 1: the scenes' serial chains of square roots and
      // divisions overlap in the processor instead of waiting on each other.
      int frames = 0;
      for (int i = 0; i < num_envs(); ++i) {
        active_[i] = !needs_reset_[i];
        if (active_[i]) {
          tasks_[i].begin_step(actions + static_cast<std::size_t>(i) * width);
          frames = std::max(frames, tasks_[i].frames_per_decision());
        }
      }
      for (int f = 0; f < frames; ++f)
        for (int i = 0; i < num_envs(); ++i)
          if (active_[i]) tasks_[i].step_frame();
      for (int i = 0; i < num_envs(); ++i) {
        if (!active_[i]) { reset_one(i, out); continue; }
        bool terminated = false;
        const double reward =
            tasks_[i].finish_step(out.observations + static_cast<std::size_t>(i) * obs_size_, &terminated);
        finish_one(i, reward, terminated, out);
      }
    } else {
      for (int i = 0; i < num_envs(); ++i) {
        if (needs_reset_[i]) { reset_one(i, out); continue; }
        bool terminated = false;
        const double reward = tasks_[i].step(actions + static_cast<std::size_t>(i) * width,
                                             out.observations + static_cast<std::size_t>(i) * obs_size_, &terminated);
        finish_one(i, reward, terminated, out);
      }
    }
  }

 private:
  template <class T, class = void>
  struct has_phased_step : std::false_type {};
  template <class T>
  struct has_phased_step<T, std::void_t<decltype(T::kPhasedStep)>> : std::bool_constant<T::kPhasedStep> {};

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
  std::vector<std::uint8_t> active_;
  int obs_size_;
  int max_episode_steps_;
};

}  // namespace splkeeper::tasks
