// The keeper's motion table: a motion is a row plus its values, the state machine walks through
// a row's phases on their timings, each phase's footprint moves linearly from its start to its
// end and the contact test follows it, and a footprint offset to one side covers that side only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "splkeeper/sim/keeper.hpp"
#include "splkeeper/sim/motions.hpp"
#include "splkeeper/sim/scene.hpp"

namespace {

using splkeeper::sim::Footprint;
using splkeeper::sim::footprint_touched;
using splkeeper::sim::interpolate;
using splkeeper::sim::kEventBallInGoal;
using splkeeper::sim::kEventBallTouchedKeeper;
using splkeeper::sim::Keeper;
using splkeeper::sim::KeeperParams;
using splkeeper::sim::kMotionGenuflect;
using splkeeper::sim::kMotionStand;
using splkeeper::sim::kUntilNextMotion;
using splkeeper::sim::Motion;
using splkeeper::sim::MotionPhase;
using splkeeper::sim::MotionTable;
using splkeeper::sim::Pose2;
using splkeeper::sim::Scene;
using splkeeper::sim::SceneConfig;
using splkeeper::sim::standard_motions;
using splkeeper::sim::Vec2;

// A dive to the left defined only here: the body falls to the keeper's left and lies there,
// covering 0-600 mm to its left; its values play the part of preset values.
constexpr double kDiveFallS = 0.3, kDiveLyingS = 1.5, kDiveGetUpS = 1.0;
constexpr int kMotionDiveLeft = 2;

std::shared_ptr<const MotionTable> table_with_dive_left(const KeeperParams& p = {}) {
  std::vector<Motion> rows = standard_motions(p.motions);
  const Footprint stand = rows[kMotionStand].phases[0].start;
  const Footprint lying{100.0, 300.0, 0.0, 300.0};
  rows.push_back({"dive_left",
                  {{"diving", kDiveFallS, false, false, stand, lying},
                   {"lying", kDiveLyingS, false, false, lying, lying},
                   {"getting_up", kDiveGetUpS, false, false, lying, stand}}});
  return std::make_shared<const MotionTable>(rows);
}

SceneConfig exact_config() {
  SceneConfig config;
  config.perception.percept_noise_scale = 0.0;
  return config;
}

// The events of a straight shot along -x at `lateral_mm` (keeper frame, left positive) at a
// keeper in front of the goal who started `motion` `lead_s` before the kick; the ball's least x
// at a frame's end goes to *min_x.
std::uint32_t shot_events(std::shared_ptr<const MotionTable> table, int motion, double lateral_mm, double lead_s,
                          double* min_x = nullptr) {
  Scene scene(exact_config(), std::move(table));
  scene.place({{-3000.0, lateral_mm}, {0.0, 0.0}}, Pose2{{-4300.0, 0.0}, 0.0});
  if (motion != kMotionStand) scene.keeper().start_motion(motion);
  scene.step_frames(scene.frames_for(lead_s));
  scene.kick({-1500.0, 0.0});
  std::uint32_t events = 0;
  double least = scene.ball().position.x;
  for (int i = 0; i < 90; ++i) {
    events |= scene.step_frames(1);
    least = std::min(least, scene.ball().position.x);
  }
  if (min_x) *min_x = least;
  return events;
}

TEST(MotionTableTest, AMotionDefinedOutsideTheCoreStopsBallsOnItsSideOnly) {
  const auto dive = table_with_dive_left();
  // Lying on its left: a shot 450 mm to the left is stopped ...
  double min_x = 0.0;
  const std::uint32_t left = shot_events(dive, kMotionDiveLeft, 450.0, 0.4, &min_x);
  EXPECT_TRUE(left & kEventBallTouchedKeeper);
  EXPECT_FALSE(left & kEventBallInGoal);
  // Pushed out by the lying body's front edge (100 mm ahead of the keeper), plus the ball.
  EXPECT_GE(min_x, -4300.0 + 100.0 + 50.0 - 1e-6);
  // ... one 150 mm to the right passes, which the symmetric genuflect would have stopped.
  const std::uint32_t right = shot_events(dive, kMotionDiveLeft, -150.0, 0.4);
  EXPECT_FALSE(right & kEventBallTouchedKeeper);
  EXPECT_TRUE(right & kEventBallInGoal);
  const std::uint32_t genuflect = shot_events(dive, kMotionGenuflect, -150.0, 0.4);
  EXPECT_TRUE(genuflect & kEventBallTouchedKeeper);
  // The scene's reach bound holds the dive's farthest corner.
  Scene scene(exact_config(), dive);
  EXPECT_GE(scene.keeper_reach_mm(), std::hypot(100.0, 600.0) + scene.config().ball.radius_mm);
}

TEST(MotionTableTest, StateMachineWalksThroughAMotionsPhasesOnTheirTimings) {
  const KeeperParams p;
  Keeper keeper(p, table_with_dive_left(p));
  keeper.place({{-4300.0, 0.0}, 0.0});
  keeper.start_motion(kMotionDiveLeft);
  EXPECT_STREQ(keeper.state_name(), "diving");
  const Pose2 at_start = keeper.pose();
  const double dt = 1e-3;
  std::vector<std::string> names{keeper.state_name()};
  std::vector<double> changes;
  for (int i = 1; i <= 3000; ++i) {  // the genuflect then lasts to the end
    keeper.command({60.0, 40.0, 0.2});  // ignored until the keeper is up
    keeper.start_motion(kMotionGenuflect);  // so is another motion
    keeper.advance(dt);
    if (names.back() != keeper.state_name()) {
      names.push_back(keeper.state_name());
      changes.push_back(i * dt);
    }
    if (names.back() != "walking") {
      ASSERT_EQ(keeper.pose().position.x, at_start.position.x) << i;
      ASSERT_EQ(keeper.pose().position.y, at_start.position.y) << i;
    }
  }
  // Up after its phases, then the genuflect starts at once and the walk never began.
  const std::vector<std::string> expected{"diving", "lying", "getting_up", "standing", "blocking"};
  ASSERT_EQ(names.size(), 5u);
  EXPECT_EQ(names, expected);
  const double ends[] = {kDiveFallS, kDiveFallS + kDiveLyingS, kDiveFallS + kDiveLyingS + kDiveGetUpS};
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(changes[k], ends[k], dt + 1e-9) << names[k + 1];
  EXPECT_NEAR(changes[3], ends[2] + dt, dt + 1e-9);  // the next step after standing up
}

// Checks the contact test against a ball 1 mm inside and 1 mm outside each side of `f`.
void expect_contact_follows(const Keeper& keeper, const Footprint& f, double r, const std::string& where) {
  const Vec2 centre{f.forward_mm, f.lateral_mm};
  const Vec2 sides[] = {{f.half_depth_mm + r, 0.0}, {-f.half_depth_mm - r, 0.0}, {0.0, f.half_width_mm + r},
                        {0.0, -f.half_width_mm - r}};
  for (const Vec2& side : sides) {
    const Vec2 unit = side * (1.0 / side.norm());
    const Vec2 inside = keeper.frame().to_field(centre + side - unit);
    const Vec2 outside = keeper.frame().to_field(centre + side + unit);
    EXPECT_EQ(footprint_touched(keeper.frame().to_local(inside), keeper.footprint(), r), 1.0) << where;
    EXPECT_EQ(footprint_touched(keeper.frame().to_local(outside), keeper.footprint(), r), 0.0) << where;
  }
}

TEST(MotionTableTest, EachPhasesFootprintMovesLinearlyAndTheContactTestFollowsIt) {
  const KeeperParams p;
  const auto table = table_with_dive_left(p);
  const double r = SceneConfig{}.ball.radius_mm;
  for (int id = 0; id < table->size(); ++id) {
    double begun = 0.0;  // time at the phase's start
    for (const MotionPhase& phase : (*table)[id].phases) {
      const bool lasting = phase.duration_s == kUntilNextMotion;
      for (double fraction : {0.0, 0.25, 0.5, 0.75, 1.0 - 1e-9}) {
        Keeper keeper(p, table);
        keeper.place({{-4000.0, 300.0}, 0.7});  // turned, so that the frame matters
        keeper.start_motion(id);
        keeper.advance(begun + (lasting ? 1e3 * fraction : fraction * phase.duration_s));
        const std::string where = (*table)[id].name + "/" + phase.name + " at " + std::to_string(fraction);
        ASSERT_EQ(keeper.state_name(), phase.name) << where;
        const Footprint expected = interpolate(phase.start, phase.end, fraction);
        const Footprint now = keeper.footprint();
        EXPECT_NEAR(now.half_depth_mm, expected.half_depth_mm, 1e-6) << where;
        EXPECT_NEAR(now.half_width_mm, expected.half_width_mm, 1e-6) << where;
        EXPECT_NEAR(now.forward_mm, expected.forward_mm, 1e-6) << where;
        EXPECT_NEAR(now.lateral_mm, expected.lateral_mm, 1e-6) << where;
        expect_contact_follows(keeper, expected, r, where);
      }
      begun += phase.duration_s;
    }
  }
}

TEST(MotionTableTest, UnobservedJumpsSeeTheOffsetFootprint) {
  // Contact-free jumps bound the keeper by its motion's box, offsets included: playing dives out
  // with them ends as frame stepping does, up to the rare contact in another sub-step (as often
  // as with the symmetric genuflect: 33 and 32 of 5000 shots).
  const auto dive = table_with_dive_left();
  splkeeper::sim::Rng rng(7, 0);
  const int shots = 500;
  int agree = 0, touched = 0;
  for (int i = 0; i < shots; ++i) {
    Scene frames(SceneConfig{}, dive);
    frames.seed(1, static_cast<std::uint64_t>(i));
    const Pose2 keeper{{rng.uniform(-4400.0, -4000.0), rng.uniform(-400.0, 400.0)}, rng.uniform(-0.5, 0.5)};
    const Vec2 ball{rng.uniform(-3500.0, -2000.0), rng.uniform(-1500.0, 1500.0)};
    const Vec2 d = Vec2{-4500.0, rng.uniform(-1500.0, 1500.0)} - ball;
    frames.place({ball, {0.0, 0.0}}, keeper);
    frames.kick(d * (rng.uniform(500.0, 2000.0) / d.norm()));
    frames.keeper().start_motion(kMotionDiveLeft);
    Scene jumps = frames;
    const auto play_out = [](Scene& scene, bool jump) {
      while (scene.time_s() < 15.0) {
        const std::uint32_t e = jump ? scene.advance_unobserved(15.0 - scene.time_s()) : scene.step_frames(1, false);
        for (std::uint32_t end : {kEventBallInGoal, splkeeper::sim::kEventBallOut, splkeeper::sim::kEventBallStopped})
          if (e & end) return end;
      }
      return 0u;
    };
    const std::uint32_t a = play_out(frames, false), b = play_out(jumps, true);
    agree += a == b && frames.ball_touched_keeper() == jumps.ball_touched_keeper();
    touched += frames.ball_touched_keeper();
  }
  EXPECT_GE(agree, shots * 98 / 100);
  EXPECT_GT(touched, shots / 20);
}

TEST(MotionTableTest, TheGenuflectRowIsThePapersBlock) {
  KeeperParams p;
  p.motions.block_spread_s = 0.25;
  p.motions.block_half_width_mm = 230.0;
  const MotionTable table(p.motions);
  const Motion& block = table[kMotionGenuflect];
  ASSERT_EQ(block.phases.size(), 3u);
  EXPECT_EQ(block.phases[0].duration_s, 0.25);
  EXPECT_EQ(block.phases[0].end.half_width_mm, 230.0);
  EXPECT_EQ(block.phases[2].end.half_width_mm, p.motions.stand_half_width_mm);
  // Symmetric: the bounds are centred on the keeper and as wide as the spread legs.
  EXPECT_EQ(table.bounds(kMotionGenuflect).lateral_mm, 0.0);
  EXPECT_EQ(table.bounds(kMotionGenuflect).half_width_mm, 230.0);
  EXPECT_EQ(table.reach_mm(), std::hypot(p.motions.footprint_half_depth_mm, 230.0));
}

TEST(MotionTableTest, RefusesATableWithoutALastingStand) {
  const KeeperParams p;
  std::vector<Motion> rows = standard_motions(p.motions);
  rows[kMotionStand].phases[0].duration_s = 1.0;
  EXPECT_THROW(MotionTable{rows}, std::invalid_argument);
  rows = standard_motions(p.motions);
  rows[kMotionGenuflect].phases[1].duration_s = -1.0;
  EXPECT_THROW(MotionTable{rows}, std::invalid_argument);
}

}  // namespace
