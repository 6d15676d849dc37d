// A task's spec: what it observes, which actions it takes and how its episodes end. Each task
// declares its spec in its own header; the bindings export it and check actions against it, and
// the Python envs build their spaces from it.
#pragma once

#include <cstdint>

#include "splkeeper/tasks/common.hpp"

namespace splkeeper::tasks {

// The observation vector: `size` entries, each with its name, unit and clip bounds.
struct ObservationSpec {
  int size;
  const char* const* names;
  const char* const* units;
  const float* low;
  const float* high;
};

// How an action is given: one index, or one index per axis (Gymnasium's Discrete, MultiDiscrete).
enum class ActionKind : int { kDiscrete = 0, kMultiDiscrete = 1 };
inline constexpr const char* kActionKindNames[] = {"discrete", "multidiscrete"};

inline constexpr int kMaxActionWidth = 4;

// An action is `width` int32 numbers; number i is one of 0 .. sizes[i] - 1.
struct ActionSpec {
  ActionKind kind = ActionKind::kDiscrete;
  int width = 1;
  int sizes[kMaxActionWidth] = {};
  const char* names[kMaxActionWidth] = {};  // what number i is
  const char* const* choices = nullptr;     // a discrete action's value names (sizes[0] of them), if any
};

// Which number of `action` (`width` of them) lies outside its range, or -1 when none does.
template <class Int>
int first_bad_action_number(const ActionSpec& spec, const Int* action) {
  for (int i = 0; i < spec.width; ++i)
    if (action[i] < 0 || action[i] >= spec.sizes[i]) return i;
  return -1;
}

struct TaskSpec {
  const char* name;
  ObservationSpec observation;
  ActionSpec action;
  const Outcome* outcomes;  // how the task's episodes can end
  int num_outcomes;
  int max_episode_steps;  // the time limit, decisions, that `gymnasium.make` applies
};

}  // namespace splkeeper::tasks
