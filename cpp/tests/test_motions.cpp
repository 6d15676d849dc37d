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

using splkeeper::sim::kMotionJumpLeft;
using splkeeper::sim::kMotionJumpRight;

// The standard table with the side jumps offered (B-Human's keeperJumpingOn).
KeeperParams jumping_params() {
  KeeperParams p;
  p.motions.side_jumps = 1;
  return p;
}

std::shared_ptr<const MotionTable> table_with_jumps(const KeeperParams& p = jumping_params()) {
  return std::make_shared<const MotionTable>(p.motions);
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
  const auto dive = table_with_jumps();
  // Lying on its left: a shot 450 mm to the left is stopped ...
  double min_x = 0.0;
  const std::uint32_t left = shot_events(dive, kMotionJumpLeft, 450.0, 0.4, &min_x);
  EXPECT_TRUE(left & kEventBallTouchedKeeper);
  EXPECT_FALSE(left & kEventBallInGoal);
  // Pushed out by the lying body's front edge (100 mm ahead of the keeper), plus the ball.
  EXPECT_GE(min_x, -4300.0 + 100.0 + 50.0 - 1e-6);
  // ... one 150 mm to the right passes, which the symmetric genuflect would have stopped.
  const std::uint32_t right = shot_events(dive, kMotionJumpLeft, -150.0, 0.4);
  EXPECT_FALSE(right & kEventBallTouchedKeeper);
  EXPECT_TRUE(right & kEventBallInGoal);
  const std::uint32_t genuflect = shot_events(dive, kMotionGenuflect, -150.0, 0.4);
  EXPECT_TRUE(genuflect & kEventBallTouchedKeeper);
  // The scene's reach bound holds the dive's farthest corner.
  Scene scene(exact_config(), dive);
  EXPECT_GE(scene.keeper_reach_mm(), std::hypot(100.0, 600.0) + scene.config().ball.radius_mm);
}

TEST(MotionTableTest, StateMachineWalksThroughAMotionsPhasesOnTheirTimings) {
  const KeeperParams p = jumping_params();
  const splkeeper::sim::MotionParams& m = p.motions;
  Keeper keeper(p, table_with_jumps(p));
  keeper.place({{-4300.0, 0.0}, 0.0});
  keeper.start_motion(kMotionJumpLeft);
  EXPECT_STREQ(keeper.state_name(), "blocking");
  const Pose2 at_start = keeper.pose();
  const double dt = 1e-3;
  std::vector<std::string> names{keeper.state_name()};
  std::vector<double> changes;
  for (int i = 1; i <= 7500; ++i) {  // the genuflect then lasts to the end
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
  const std::vector<std::string> expected{"blocking", "down", "getting_up", "standing", "blocking"};
  ASSERT_EQ(names.size(), 5u);
  EXPECT_EQ(names, expected);
  const double fallen = m.jump_start_s + m.jump_fall_s;
  const double ends[] = {fallen, fallen + m.jump_down_s, fallen + m.jump_down_s + m.jump_get_up_s};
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
  const KeeperParams p = jumping_params();
  const auto table = table_with_jumps(p);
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
  const auto dive = table_with_jumps();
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
    frames.keeper().start_motion(kMotionJumpLeft);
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

// Whether a straight shot along -x whose centre crosses the keeper's y-axis at `lateral_mm`
// (keeper frame) exactly `at_s` after the keeper starts `motion` touches the keeper.
bool touched_when_crossing_at(const KeeperParams& p, int motion, double lateral_mm, double at_s) {
  SceneConfig config = exact_config();
  config.keeper = p;
  Scene scene(config);
  const double keeper_x = -4300.0, speed = 2500.0, flight_s = 0.5;
  // Kicked after whole frames, from where the rolling ball reaches the keeper's x at `at_s`.
  const int before = std::max(0, static_cast<int>(std::floor((at_s - flight_s) / scene.frame_s())));
  const double t = at_s - before * scene.frame_s(), a = config.ball.rolling_deceleration_mm_s2;
  const double distance = speed * t - 0.5 * a * t * t;
  scene.place({{keeper_x + distance, lateral_mm}, {0.0, 0.0}}, Pose2{{keeper_x, 0.0}, 0.0});
  scene.keeper().start_motion(motion);
  if (before > 0) scene.step_frames(before, false);
  scene.kick({-speed, 0.0});
  for (int i = 0; i < 60 && !(scene.ball_touched_keeper()); ++i) scene.step_frames(1, false);
  return scene.ball_touched_keeper();
}

TEST(MotionTableTest, ABallJustInsideTheFootprintAtAPhasesEndIsStoppedAndJustOutsidePasses) {
  for (const bool nao : {false, true}) {
    KeeperParams p = jumping_params();
    if (nao) {  // the nao preset's genuflect (B-Human's keyframes); the jumps are the same in both
      p.motions.block_from_stand_s = 0.083;
      p.motions.block_spread_s = 0.353;
      p.motions.block_down_s = 1.564;
      p.motions.block_recover_s = 0.25;
      p.motions.block_stand_up_s = 2.1;
    }
    const MotionTable table(p.motions);
    const double r = SceneConfig{}.ball.radius_mm;
    for (int id = 0; id < table.size(); ++id) {
      double end_s = 0.0;
      const std::vector<MotionPhase>& phases = table[id].phases;
      for (std::size_t k = 0; k < phases.size() && phases[k].duration_s != kUntilNextMotion; ++k) {
        end_s += phases[k].duration_s;
        const Footprint& f = phases[k].end;
        // A side whose edge is outermost at the phase's end (not farther out just before or
        // after it): the far side of a falling jump's body, either side of the genuflect.
        const Footprint& next = k + 1 < phases.size() ? phases[k + 1].end : table.standing();
        const auto left_of = [](const Footprint& g) { return g.lateral_mm + g.half_width_mm; };
        const auto right_of = [](const Footprint& g) { return g.half_width_mm - g.lateral_mm; };
        const bool use_left = left_of(f) >= std::max(left_of(phases[k].start), left_of(next)) - 1e-9;
        const double left = left_of(f), right = -right_of(f);
        const double edge = use_left ? left + r : right - r, inward = use_left ? -1.0 : 1.0;
        const std::string where = table[id].name + " phase " + std::to_string(k) + (nao ? " (nao)" : " (paper)");
        EXPECT_TRUE(touched_when_crossing_at(p, id, edge + 8.0 * inward, end_s)) << where;
        EXPECT_FALSE(touched_when_crossing_at(p, id, edge - 8.0 * inward, end_s)) << where;
      }
    }
  }
}

TEST(MotionTableTest, NaoGenuflectIsBHumansKeyframeTiming) {
  // keyframeMotionEngine.cfg: full spread after 0.436 s, held to 2 s (InterceptBall), legs
  // closed at 2.25 s, upright at 4.35 s; the keeper can act again only then.
  KeeperParams p;
  p.motions.block_from_stand_s = 0.083;
  p.motions.block_spread_s = 0.353;
  p.motions.block_down_s = 1.564;
  p.motions.block_recover_s = 0.25;
  p.motions.block_stand_up_s = 2.1;
  Keeper keeper(p);
  keeper.place({{-4300.0, 0.0}, 0.0});
  keeper.start_motion(kMotionGenuflect);
  const double dt = 1e-3;
  double spread_at = -1.0, closed_at = -1.0, up_at = -1.0;
  for (int i = 1; i <= 5000 && up_at < 0.0; ++i) {
    keeper.advance(dt);
    const double w = keeper.footprint().half_width_mm;
    if (spread_at < 0.0 && w >= p.motions.block_half_width_mm - 1e-9) spread_at = i * dt;
    if (spread_at > 0.0 && closed_at < 0.0 && w <= p.motions.stand_half_width_mm + 1e-9) closed_at = i * dt;
    if (keeper.phase().can_act) up_at = i * dt;
  }
  EXPECT_NEAR(spread_at, 0.436, 2 * dt);
  EXPECT_NEAR(closed_at, 2.25, 2 * dt);
  EXPECT_NEAR(up_at, 4.35, 2 * dt);
}

TEST(MotionTableTest, JumpsAreInertUnlessOfferedAndMirrorEachOther) {
  const MotionTable off(KeeperParams{}.motions), on(jumping_params().motions);
  Keeper keeper(KeeperParams{});
  keeper.place({{-4300.0, 0.0}, 0.0});
  keeper.start_motion(kMotionJumpLeft);
  EXPECT_EQ(keeper.motion(), kMotionStand);
  EXPECT_EQ(off.reach_mm(), std::hypot(50.0, 200.0));  // the genuflect's, as before the jumps
  EXPECT_GT(on.reach_mm(), 600.0);
  const Footprint l = on.bounds(kMotionJumpLeft), r = on.bounds(kMotionJumpRight);
  EXPECT_EQ(l.lateral_mm, -r.lateral_mm);
  EXPECT_EQ(l.half_width_mm, r.half_width_mm);
  // The lying body covers from the keeper's far side to 600 mm (InterceptBall's jumpRadius).
  EXPECT_NEAR(l.lateral_mm + l.half_width_mm, 600.0, 1e-9);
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
  EXPECT_EQ(table.reach_mm(), std::hypot(p.motions.footprint_half_depth_mm, 230.0));  // no jump offered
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
