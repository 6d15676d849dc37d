// A core keeper behind one call, to play it in one Python Keeper scene (renders, demos): built by
// keeper_policy (bind_learn.cpp, which knows the agents), called by KeeperCore.act (bind_envs.cpp).
#pragma once

#include <nanobind/nanobind.h>

#include <cstdint>
#include <functional>
#include <string>

#include "splkeeper/tasks/keeper.hpp"

namespace splkeeper::bindings {

namespace nb = nanobind;

struct KeeperPolicy {
  std::string agent;
  // Writes the task's per-axis action (walk levels, motion) for the scene now.
  std::function<void(const tasks::KeeperTask&, const float* obs, std::int32_t* action)> act;
};

// The keeper `agent` of a native keeper run (learned ones from `settings` and one weights array)
// under a resolved core config; ValueError for an unknown agent or weights of the wrong size.
KeeperPolicy keeper_policy(const std::string& agent, const nb::dict& config, const nb::dict& settings,
                           nb::handle weights);

}  // namespace splkeeper::bindings
