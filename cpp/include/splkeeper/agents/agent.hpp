// The interface every native agent offers to the trainer and the evaluator.
//
// An agent is any class with these members (a compile-time interface, no virtual calls in the
// step loop); Task is tasks::CatchTask or tasks::PositionTask, `obs` the task's observation
// (float, task.obs size) and `action` the task's action (int32 x task.action_width()):
//
//   void seed(std::uint64_t seed, std::uint64_t stream);
//       Re-seeds the agent's own RNG (exploration, random baselines).
//   void start(const Task& task, const float* obs, std::int32_t* action);
//       First decision of an episode.
//   void step(const Task& task, double reward, const float* obs, std::int32_t* action);
//       Reward of the previous action, then the next decision. Learners update here.
//   void end(const Task& task, double reward, bool terminated, const float* obs);
//       Last reward of an episode: `terminated` for a terminal state (no bootstrap), false for a
//       time-limit cut (learners bootstrap from `obs`). Learners decay their exploration here.
//   void act(const Task& task, const float* obs, std::int32_t* action) const;
//       Greedy decision without learning (evaluation). Agents that remember between decisions
//       (a behaviour's state, a plan, a random generator) keep that memory mutable for it.
//   static constexpr bool kLearns;
//       Whether training changes the agent (false for hand-coded keepers). A learning agent also
//       has num_weights, get_weights / set_weights and learner_states / set_learner_states
//       (learn::LearnerState per learner), which the trainer's checkpoints save and restore.
//
// Hand-coded keepers may read the task's scene (the keeper's own ball estimate, its pose),
// never the true ball: they see what the robot would see. Learned agents use `obs` only.
#pragma once

#include <cstdint>

#include "splkeeper/sim/rng.hpp"

namespace splkeeper::agents {

// Writes a joint index or per-axis levels for a task with `axes` action axes of `levels` each.
inline void write_levels(const int* levels, int axes, int num_levels, bool joint, std::int32_t* action) {
  if (!joint) {
    for (int i = 0; i < axes; ++i) action[i] = levels[i];
    return;
  }
  std::int32_t index = 0;
  for (int i = 0; i < axes; ++i) index = index * num_levels + levels[i];
  action[0] = index;
}

// The plumbing of a hand-coded keeper that decides from the current state alone: start and step
// decide with Derived::act, end learns nothing, seed does nothing (random keepers hide it with
// their own). Derived is the keeper (CRTP), Task the task it plays.
template <class Derived, class Task>
class HandCodedKeeper {
 public:
  static constexpr bool kLearns = false;

  void seed(std::uint64_t /*seed*/, std::uint64_t /*stream*/) {}
  void start(const Task& task, const float* obs, std::int32_t* action) { self().act(task, obs, action); }
  void step(const Task& task, double /*reward*/, const float* obs, std::int32_t* action) {
    self().act(task, obs, action);
  }
  void end(const Task& /*task*/, double /*reward*/, bool /*terminated*/, const float* /*obs*/) {}

 private:
  Derived& self() { return static_cast<Derived&>(*this); }
};

// A hand-coded keeper that draws from its own RNG (a seed replays it), so evaluation with act()
// is random too.
template <class Derived, class Task>
class RandomHandCodedKeeper : public HandCodedKeeper<Derived, Task> {
 public:
  void seed(std::uint64_t seed, std::uint64_t stream) { rng_.seed(seed, stream, sim::RngDomain::kAgent); }

 protected:
  mutable sim::Rng rng_;
};

}  // namespace splkeeper::agents
