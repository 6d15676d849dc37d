// Walk-only frames in SIMD lanes: each lane ends each frame with the bits of its scene stepped
// alone (the keeper's walk, the carpet's bounds and the clock), on each instruction set this CPU
// runs, through ramps, stops and starts, and at the carpet's edge.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "splkeeper/sim/perception_lanes.hpp"
#include "splkeeper/sim/rng.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/sim/walk_lanes.hpp"
#include "lane_testing.hpp"

namespace {

using splkeeper::sim::BallState;
using splkeeper::sim::PerceptionLanes;
using splkeeper::sim::Pose2;
using splkeeper::sim::Rng;
using splkeeper::sim::Scene;
using splkeeper::sim::SceneConfig;
using splkeeper::sim::WalkLanes;
using splkeeper::sim::WalkVelocity;

using splkeeper_tests::same_bits;

class WalkLanesTest : public ::testing::TestWithParam<splkeeper::sim::LaneIsa> {};

TEST_P(WalkLanesTest, EveryLaneMatchesItsSceneSteppedAlone) {
  const splkeeper::sim::LaneIsa isa = GetParam();
  SceneConfig config;
  config.keeper.max_forward_mm_s = 300.0;  // faster than the paper's walk, to reach the carpet's edge
  config.keeper.max_sideways_mm_s = 200.0;
  const int n = 23;  // not a multiple of any vector width
  std::vector<Scene> alone(n, Scene(config)), laned(n, Scene(config));
  Rng rng(5, 0);
  for (int i = 0; i < n; ++i) {
    // Ball at rest far away; keepers spread over the field, some at the carpet's edge.
    const BallState ball{{2000.0, 2500.0}, {}};
    const double edge_x = -(0.5 * config.field.length_mm + config.field.border_strip_mm) + 2.0;
    const Pose2 keeper{{i % 4 == 0 ? edge_x : rng.uniform(-4000.0, 0.0), rng.uniform(-2500.0, 2500.0)},
                       rng.uniform(-3.1, 3.1)};
    alone[i].seed(1, i);
    laned[i].seed(1, i);
    alone[i].place(ball, keeper);
    laned[i].place(ball, keeper);
  }
  WalkLanes walk;
  walk.resize(n);
  PerceptionLanes inputs;
  inputs.resize(n);
  const Scene& first = laned[0];
  const WalkLanes::Constants constants{first.keeper().params(),      first.frame_s(),
                                       first.carpet_half_length_mm(), first.carpet_half_width_mm(),
                                       0.0,                           1.0};
  for (int decision = 0; decision < 12; ++decision) {
    for (int i = 0; i < n; ++i) {
      // Backwards, forwards, sideways and turning; every third decision some keepers stop.
      const WalkVelocity command = (decision + i) % 3 == 0
                                       ? WalkVelocity{}
                                       : WalkVelocity{rng.uniform(-300.0, 300.0), rng.uniform(-200.0, 200.0),
                                                      rng.uniform(-0.3, 0.3)};
      alone[i].keeper().command(command);
      laned[i].keeper().command(command);
      ASSERT_TRUE(laned[i].walk_only_ahead(6)) << "scene " << i;
      walk.load(i, laned[i].walk_only_state());
    }
    for (int frame = 0; frame < 6; ++frame) {
      for (int i = 0; i < n; ++i) EXPECT_EQ(alone[i].step_frames(1, false), laned[i].walk_only_events());
      walk.frame(constants, n, inputs.keeper_inputs(), isa);
    }
    for (int i = 0; i < n; ++i) {
      Scene::WalkOnlyState state = laned[i].walk_only_state();
      walk.store(i, state);
      laned[i].set_walk_only_state(state);
      ASSERT_TRUE(same_bits(alone[i].walk_only_state(), laned[i].walk_only_state()))
          << "scene " << i << ", decision " << decision;
      ASSERT_EQ(alone[i].keeper().motion(), laned[i].keeper().motion());
    }
  }
  // The keepers did walk, and the ones at the edge stayed on the carpet.
  for (int i = 0; i < n; ++i) {
    EXPECT_GE(laned[i].keeper().pose().position.x, -first.carpet_half_length_mm());
    EXPECT_GT(laned[i].time_s(), 2.0);
  }
}

INSTANTIATE_TEST_SUITE_P(InstructionSets, WalkLanesTest, ::testing::ValuesIn(splkeeper_tests::lane_isas()),
                         splkeeper_tests::lane_isa_test_name);

TEST(WalkLanesTest, NotWalkOnlyNearTheBallOrWhileTheBallRolls) {
  SceneConfig config;
  Scene scene(config);
  scene.place({{-4100.0, 0.0}, {}}, Pose2{{-4300.0, 0.0}, 0.0});
  EXPECT_FALSE(scene.walk_only_ahead(6));  // within reach of the spread legs (256 mm)
  scene.place({{-4040.0, 0.0}, {}}, Pose2{{-4300.0, 0.0}, 0.0});
  EXPECT_TRUE(scene.walk_only_ahead(6));  // standing still 4 mm out of reach
  scene.keeper().command({60.0, 0.0, 0.0});
  EXPECT_FALSE(scene.walk_only_ahead(6));  // walking up to 12 mm towards it in 0.2 s...
  EXPECT_TRUE(scene.walk_only_ahead(1));   // ...but 2 mm in one frame
  scene.place({{-1000.0, 0.0}, {}}, Pose2{{-4300.0, 0.0}, 0.0});
  EXPECT_TRUE(scene.walk_only_ahead(6));
  scene.kick({-500.0, 0.0});
  EXPECT_FALSE(scene.walk_only_ahead(6));
  scene.place({{-4400.0, 800.0}, {}}, Pose2{{-3000.0, 0.0}, 0.0});
  EXPECT_FALSE(scene.walk_only_ahead(6));  // at the goal
}

}  // namespace
