// A task's spec: what it observes, which actions it takes and how its episodes end. Each task
// declares its spec in its own header; the bindings export it and check actions against it, and
// the Python envs build their spaces from it. Std-only, so the robot-side runtime (deploy/) includes it.
#pragma once

#include <type_traits>

namespace splkeeper::tasks {

// Which view of the ball the observation is built from.
enum class ObservationSource : int {
  kEstimate = 0,  // the keeper's Kalman-filtered ball model (default, as on the robot)
  kPercept = 1,   // the last raw percept (position only)
  kTrue = 2,      // the simulator's ground truth, no noise
};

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

// The true outcome of a shot, known once the ball is resolved.
enum class Outcome : int {
  kNone = 0,     // not resolved yet (episode running or cut by the time limit)
  kSaved = 1,    // the ball touched the keeper and did not end in the goal
  kGoal = 2,     // the ball ended wholly over the goal line inside the mouth
  kWide = 3,     // the ball left the field without touching the keeper
  kStopped = 4,  // the ball came to rest in the field without touching the keeper
};

// Outcome names, indexed by the Outcome code (the codes the batch envs and metrics report).
inline constexpr const char* kOutcomeNames[] = {"none", "saved", "goal", "wide", "stopped"};
inline constexpr int kOutcomeCount = static_cast<int>(sizeof(kOutcomeNames) / sizeof(kOutcomeNames[0]));

constexpr const char* outcome_name(Outcome o) { return kOutcomeNames[static_cast<int>(o)]; }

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
