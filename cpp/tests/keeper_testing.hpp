// The learned keeper's tuned feature coders (agents/settings.py TASK_DEFAULTS["keeper"]), for the
// tests that build a keeper or export its policies.
#pragma once

#include <vector>

#include "splkeeper/agents/keeper_agent.hpp"
#include "splkeeper/learn/features.hpp"
#include "splkeeper/tasks/keeper.hpp"

namespace splkeeper_tests {

namespace agents = splkeeper::agents;
namespace learn = splkeeper::learn;
namespace tasks = splkeeper::tasks;

inline learn::FeatureCoder tiles_over(const float* low, const float* high, int dims, std::vector<int> tiles,
                                      int tilings) {
  learn::TileCoderConfig c;
  c.low.assign(low, low + dims);
  c.high.assign(high, high + dims);
  c.tiles_per_dim = std::move(tiles);
  c.num_tilings = tilings;
  return learn::FeatureCoder(learn::TileCoder(c));
}
// The positioning learners' coder over the Keeper observation's five positioning values.
inline learn::FeatureCoder keeper_walk_tiles() {
  return tiles_over(tasks::kKeeperObservationLow, tasks::kKeeperObservationHigh, tasks::kPositionObservationSize,
                    {2, 2, 2, 2, 2}, 8);
}
// The catching learner's coder over the catching state.
inline learn::FeatureCoder keeper_catch_tiles() {
  return tiles_over(agents::kCatchStateLow, agents::kCatchStateHigh, agents::kCatchStateSize, {6, 6, 3}, 16);
}

}  // namespace splkeeper_tests
