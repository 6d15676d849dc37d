// The walking lanes with a task defined only here (a third task plugs in with its hooks alone):
// each lane ends each step with the bits of its scene stepped alone (the keeper's walk, the
// carpet's bounds, the clock and perception), on each instruction set this CPU runs, through
// ramps, stops and starts, and at the carpet's edge; the task's observation, reward and lane
// state come through.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <vector>

#include "splkeeper/sim/rng.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/sim/walk_lanes.hpp"
#include "lane_testing.hpp"

namespace {

using splkeeper::sim::BallState;
using splkeeper::sim::Pose2;
using splkeeper::sim::Rng;
using splkeeper::sim::Scene;
using splkeeper::sim::SceneConfig;
using splkeeper::sim::WalkVelocity;

using splkeeper_tests::same_bits;

// A keeper that walks by one of a few commands, observes its own pose and is rewarded by its x.
struct WalkTask {
  static constexpr int kObservationSize = 3;
  explicit WalkTask(const SceneConfig& config) : scene_(config) {}
  Scene& scene() { return scene_; }
  const Scene& scene() const { return scene_; }
  int frames_per_decision() const { return 6; }
  Scene scene_;
  double steps_in_lanes = 0.0;  // what the lanes hand back on release
};

struct WalkTaskLane {
  double steps;
};
template <class V>
constexpr void visit_fields(WalkTaskLane& t, V&& v) {
  v("steps", t.steps);
}

struct WalkTaskHooks {
  using Task = WalkTask;
  using Lane = WalkTaskLane;
  struct Constants {
    double reward_scale;
  };
  static std::vector<WalkVelocity>& commands() {
    static std::vector<WalkVelocity> table;
    return table;
  }
  explicit WalkTaskHooks(const WalkTask& task) : params_(task.scene().keeper().params()) {}
  Constants constants() const { return {2.0}; }
  WalkVelocity command(const std::int32_t* action) const {
    return splkeeper::sim::clip_walk_command(params_, commands()[static_cast<std::size_t>(action[0])]);
  }
  static bool may_enter(const WalkTask&) { return true; }
  static void released(WalkTask& task, const Lane& lane) { task.steps_in_lanes += lane.steps; }
  template <class F>
  static void with_variant(const Constants&, F&& f) {
    f();
  }
  template <class... None>
  static double step_values(const Constants& k, const Pose2& keeper, splkeeper::sim::Vec2,
                            const splkeeper::sim::PerceptionState&, Lane& lane, float* obs) {
    obs[0] = static_cast<float>(keeper.position.x);
    obs[1] = static_cast<float>(keeper.position.y);
    obs[2] = static_cast<float>(keeper.theta);
    lane.steps += 1.0;
    return k.reward_scale * keeper.position.x;
  }
  splkeeper::sim::KeeperParams params_;
};

using WalkLanes = splkeeper::sim::WalkLanes<WalkTaskHooks>;

class WalkLanesTest : public ::testing::TestWithParam<splkeeper::sim::LaneIsa> {};

TEST_P(WalkLanesTest, EveryLaneMatchesItsSceneSteppedAlone) {
  const splkeeper::sim::LaneIsa isa = GetParam();
  SceneConfig config;
  config.keeper.max_forward_mm_s = 300.0;  // faster than the paper's walk, to reach the carpet's edge
  config.keeper.max_sideways_mm_s = 200.0;
  const int n = 23;  // not a multiple of any vector width
  std::vector<WalkTask> alone(n, WalkTask(config)), laned(n, WalkTask(config));
  Rng rng(5, 0);
  for (int i = 0; i < n; ++i) {
    // Ball at rest far away; keepers spread over the field, some at the carpet's edge.
    const BallState ball{{2000.0, 2500.0}, {}};
    const double edge_x = -(0.5 * config.field.length_mm + config.field.border_strip_mm) + 2.0;
    const Pose2 keeper{{i % 4 == 0 ? edge_x : rng.uniform(-4000.0, 0.0), rng.uniform(-2500.0, 2500.0)},
                       rng.uniform(-3.1, 3.1)};
    for (auto* tasks : {&alone, &laned}) {
      (*tasks)[i].scene().seed(1, i);
      (*tasks)[i].scene().place(ball, keeper);
    }
  }
  // Backwards, forwards, sideways and turning, and a stop.
  std::vector<WalkVelocity>& commands = WalkTaskHooks::commands();
  commands = {WalkVelocity{}};
  for (int c = 0; c < 15; ++c)
    commands.push_back({rng.uniform(-300.0, 300.0), rng.uniform(-200.0, 200.0), rng.uniform(-0.3, 0.3)});
  WalkLanes lanes;
  lanes.resize(n, laned[0]);
  for (int i = 0; i < n; ++i) ASSERT_TRUE(lanes.adopt(i, laned[i]));
  std::vector<std::int32_t> actions(n);
  std::vector<float> obs(n * WalkTask::kObservationSize);
  for (int decision = 0; decision < 12; ++decision) {
    // Every third decision some keepers stop.
    for (int i = 0; i < n; ++i)
      actions[i] = (decision + i) % 3 == 0 ? 0 : static_cast<std::int32_t>(1 + rng.uniform_int(15));
    lanes.prepare(n, actions.data(), 1, isa);
    for (int i = 0; i < n; ++i) {
      ASSERT_TRUE(lanes.steps(i, &actions[i])) << "scene " << i;
      lanes.set_stepping(i, true);
      alone[i].scene().keeper().command(commands[actions[i]]);
      EXPECT_EQ(alone[i].scene().step_frames(6), laned[i].scene().walk_only_events());
    }
    lanes.run(n, obs.data(), isa);
    for (int i = 0; i < n; ++i) {
      const Pose2& pose = alone[i].scene().keeper().pose();
      ASSERT_EQ(obs[i * 3], static_cast<float>(pose.position.x)) << "scene " << i << ", decision " << decision;
      ASSERT_EQ(obs[i * 3 + 2], static_cast<float>(pose.theta));
      ASSERT_EQ(lanes.rewards()[i], 2.0 * pose.position.x);
      ASSERT_NE(lanes.going_on()[i], 0.0);
      if ((decision + i) % 4 != 1) continue;
      lanes.release(i, laned[i]);
      const Scene &a = alone[i].scene(), &b = laned[i].scene();
      ASSERT_TRUE(same_bits(a.walk_only_state(), b.walk_only_state())) << "scene " << i << ", decision " << decision;
      ASSERT_TRUE(same_bits(a.perception().state(), b.perception().state()));
      ASSERT_TRUE(same_bits(a.rng().state(), b.rng().state()));
      ASSERT_EQ(a.keeper().motion(), b.keeper().motion());
      ASSERT_TRUE(lanes.adopt(i, laned[i]));
    }
  }
  // The keepers did walk, the ones at the edge stayed on the carpet, and every step was counted.
  double steps = 0.0;
  for (int i = 0; i < n; ++i) {
    lanes.release(i, laned[i]);
    steps += laned[i].steps_in_lanes;
    EXPECT_GE(laned[i].scene().keeper().pose().position.x, -laned[0].scene().carpet_half_length_mm());
    EXPECT_GT(laned[i].scene().time_s(), 2.0);
  }
  EXPECT_EQ(steps, 12.0 * n);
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
