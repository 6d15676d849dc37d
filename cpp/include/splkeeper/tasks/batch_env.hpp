// N scenes of one task stepped together over caller-owned contiguous arrays.
//
// Autoreset follows Gymnasium's next-step mode: the step after an episode ended resets that
// scene, ignores its action and returns the first observation with reward 0 and both end flags
// false. Scene i draws its numbers from the stream (seed, i), so env 0 of a batch and a single
// env with the same seed run identical episodes.
#pragma once

#include <cstdint>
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

 private:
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
  int obs_size_;
  int max_episode_steps_;
};

}  // namespace splkeeper::tasks
