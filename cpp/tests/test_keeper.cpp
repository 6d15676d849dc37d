// The keeper's walk and block: commands are clipped to the walking limits, the walk obeys the
// acceleration and braking limits, the block widens and narrows the footprint on schedule, and
// the cached frame stays consistent with the pose.
#include <gtest/gtest.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <cmath>

#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/keeper.hpp"
#include "splkeeper/sim/rng.hpp"

namespace {

using splkeeper::sim::check_keeper;
using splkeeper::sim::Keeper;
using splkeeper::sim::KeeperParams;
using splkeeper::sim::kPi;
using splkeeper::sim::kRadPerDeg;
using splkeeper::sim::kMotionGenuflect;
using splkeeper::sim::kMotionStand;
using splkeeper::sim::Pose2;
using splkeeper::sim::Rng;
using splkeeper::sim::Vec2;
using splkeeper::sim::WalkVelocity;

constexpr double kDt = 1.0 / 60.0;

TEST(KeeperTest, CommandIsClippedToTheWalkingLimits) {
  Keeper keeper;  // paper preset: 60 forward, 20 back, 40 sideways, 20 deg/s
  keeper.command({500.0, 500.0, 5.0});
  EXPECT_DOUBLE_EQ(keeper.commanded().x, 60.0);
  EXPECT_DOUBLE_EQ(keeper.commanded().y, 40.0);
  EXPECT_NEAR(keeper.commanded().theta, 20.0 * kRadPerDeg, 1e-12);
  keeper.command({-500.0, -500.0, -5.0});
  EXPECT_DOUBLE_EQ(keeper.commanded().x, -20.0);  // backwards is slower
  EXPECT_DOUBLE_EQ(keeper.commanded().y, -40.0);
  EXPECT_NEAR(keeper.commanded().theta, -20.0 * kRadPerDeg, 1e-12);
  keeper.command({30.0, -10.0, 0.1});
  EXPECT_DOUBLE_EQ(keeper.commanded().x, 30.0);
  EXPECT_DOUBLE_EQ(keeper.commanded().y, -10.0);
  EXPECT_DOUBLE_EQ(keeper.commanded().theta, 0.1);

  KeeperParams nao;  // current B-Human walking limits
  nao.max_forward_mm_s = 230.0;
  nao.max_backward_mm_s = 150.0;
  nao.max_sideways_mm_s = 190.0;
  nao.max_turn_deg_s = 90.0;
  Keeper fast(nao);
  fast.command({1000.0, -1000.0, -10.0});
  EXPECT_DOUBLE_EQ(fast.commanded().x, 230.0);
  EXPECT_DOUBLE_EQ(fast.commanded().y, -190.0);
  EXPECT_NEAR(fast.commanded().theta, -0.5 * kPi, 1e-12);
  fast.command({-1000.0, 0.0, 0.0});
  EXPECT_DOUBLE_EQ(fast.commanded().x, -150.0);
}

// Checks one axis' change over a step against its acceleration (speeding up) and braking limits.
void expect_axis_change_within_limits(double before, double after, double accel, double decel, double dt,
                                      const char* axis, int step) {
  const double change = std::abs(after - before);
  const bool speeding_up = std::abs(after) > std::abs(before) && (before == 0.0 || (after > 0.0) == (before > 0.0));
  const double limit = (speeding_up ? accel : decel) * dt;
  ASSERT_LE(change, limit * (1.0 + 1e-9) + 1e-12) << axis << " at step " << step << ": " << before << " -> " << after;
  // It never jumps across zero in one step (braking ends at zero first).
  ASSERT_FALSE((before > 0.0 && after < 0.0) || (before < 0.0 && after > 0.0)) << axis << " at step " << step;
}

void check_random_walk(const KeeperParams& params, std::uint64_t seed) {
  Keeper keeper(params);
  keeper.place({{-4200.0, 0.0}, 0.0});
  Rng rng(seed, 0);
  const double max_turn = params.max_turn_deg_s * kRadPerDeg;
  for (int step = 0; step < 20000; ++step) {
    if (step % 7 == 0) {
      // Commands beyond the limits too, as a policy or a user might send them.
      keeper.command({rng.uniform(-2.0, 2.0) * params.max_forward_mm_s, rng.uniform(-2.0, 2.0) * params.max_sideways_mm_s,
                      rng.uniform(-2.0, 2.0) * max_turn});
    }
    const WalkVelocity before = keeper.velocity();
    const Vec2 position_before = keeper.pose().position;
    keeper.advance(kDt);
    const WalkVelocity& v = keeper.velocity();
    ASSERT_LE(v.x, params.max_forward_mm_s + 1e-9);
    ASSERT_GE(v.x, -params.max_backward_mm_s - 1e-9);
    ASSERT_LE(std::abs(v.y), params.max_sideways_mm_s + 1e-9);
    ASSERT_LE(std::abs(v.theta), max_turn + 1e-12);
    expect_axis_change_within_limits(before.x, v.x, params.accel_forward_mm_s2, params.decel_forward_mm_s2, kDt, "x", step);
    expect_axis_change_within_limits(before.y, v.y, params.accel_sideways_mm_s2, params.decel_sideways_mm_s2, kDt, "y",
                                     step);
    expect_axis_change_within_limits(before.theta, v.theta, params.accel_turn_deg_s2 * kRadPerDeg,
                                     params.decel_turn_deg_s2 * kRadPerDeg, kDt, "theta", step);
    // The body moves no faster than the walk allows.
    const double max_speed = std::hypot(std::max(params.max_forward_mm_s, params.max_backward_mm_s), params.max_sideways_mm_s);
    ASSERT_LE((keeper.pose().position - position_before).norm(), max_speed * kDt * (1.0 + 1e-9));
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(KeeperTest, WalkVelocityRespectsSpeedAccelerationAndBrakingLimits) {
  check_random_walk(KeeperParams{}, 1);
  KeeperParams nao;
  nao.max_forward_mm_s = 230.0;
  nao.max_backward_mm_s = 150.0;
  nao.max_sideways_mm_s = 190.0;
  nao.max_turn_deg_s = 90.0;
  check_random_walk(nao, 2);
}

TEST(KeeperTest, ReachesTheCommandedSpeedAtTheAccelerationLimit) {
  Keeper keeper;
  keeper.place({{-4200.0, 0.0}, 0.0});
  keeper.command({60.0, 0.0, 0.0});
  // 300 mm/s^2: 60 mm/s after 0.2 s (12 steps), not before.
  for (int i = 1; i <= 11; ++i) {
    keeper.advance(kDt);
    EXPECT_NEAR(keeper.velocity().x, 300.0 * i * kDt, 1e-9);
    EXPECT_LT(keeper.velocity().x, 60.0);
  }
  keeper.advance(kDt);
  keeper.advance(kDt);
  EXPECT_DOUBLE_EQ(keeper.velocity().x, 60.0);
  EXPECT_TRUE(keeper.walking());
  // Braking at 1200 mm/s^2 stops it within 3 steps; then it stands.
  keeper.command({0.0, 0.0, 0.0});
  for (int i = 0; i < 3; ++i) keeper.advance(kDt);
  EXPECT_DOUBLE_EQ(keeper.velocity().x, 0.0);
  const double stopped_x = keeper.pose().position.x;
  keeper.advance(kDt);
  EXPECT_FALSE(keeper.walking());
  EXPECT_EQ(keeper.pose().position.x, stopped_x);
}

TEST(KeeperTest, WalksAlongItsHeading) {
  Keeper keeper;
  const double heading = 30.0 * kRadPerDeg;
  keeper.place({{-4200.0, -100.0}, heading});
  keeper.command({60.0, 0.0, 0.0});
  for (int i = 0; i < 600; ++i) keeper.advance(kDt);
  const Vec2 moved = keeper.pose().position - Vec2{-4200.0, -100.0};
  EXPECT_NEAR(moved.angle(), heading, 1e-9);
  // 10 s at 60 mm/s minus the 0.1 s lost while accelerating.
  EXPECT_NEAR(moved.norm(), 60.0 * 10.0 - 60.0 * 0.1, 1.0);
  EXPECT_NEAR(keeper.pose().theta, heading, 1e-12);
  // Sideways walking is to the left of the heading.
  keeper.command({0.0, 40.0, 0.0});
  for (int i = 0; i < 12; ++i) keeper.advance(kDt);  // brake x, speed up y
  const Vec2 p0 = keeper.pose().position;
  for (int i = 0; i < 60; ++i) keeper.advance(kDt);
  const Vec2 side = keeper.pose().position - p0;
  EXPECT_NEAR(side.angle(), heading + 0.5 * kPi, 1e-9);
  EXPECT_NEAR(side.norm(), 40.0, 1e-6);
  // The field velocity is the walk velocity rotated into the field.
  EXPECT_NEAR(keeper.field_velocity().x, -40.0 * std::sin(heading), 1e-9);
  EXPECT_NEAR(keeper.field_velocity().y, 40.0 * std::cos(heading), 1e-9);
}

TEST(KeeperTest, WalkingWhileTurningFollowsACircle) {
  KeeperParams params;
  // Instant acceleration, so the whole walk runs at the command.
  params.accel_forward_mm_s2 = params.decel_forward_mm_s2 = 1e5;
  params.accel_sideways_mm_s2 = params.decel_sideways_mm_s2 = 1e5;
  params.accel_turn_deg_s2 = params.decel_turn_deg_s2 = 1e5;
  Keeper keeper(params);
  keeper.place({{0.0, 0.0}, 0.0});
  const double v = 60.0, w = 20.0 * kRadPerDeg, radius = v / w;  // about 172 mm
  keeper.command({v, 0.0, w});
  const Vec2 center{0.0, radius};  // on the left of a keeper facing +x turning left
  double turned = 0.0;
  for (int i = 0; i < 18 * 60; ++i) {  // 18 s: one full turn
    const double before = keeper.pose().theta;
    keeper.advance(kDt);
    turned += splkeeper::sim::normalize_angle(keeper.pose().theta - before);
    ASSERT_NEAR((keeper.pose().position - center).norm(), radius, 0.05) << "step " << i;
    // Facing along the circle: the heading is perpendicular to the radius.
    const Vec2 radial = keeper.pose().position - center;
    ASSERT_NEAR(radial.x * std::cos(keeper.pose().theta) + radial.y * std::sin(keeper.pose().theta), 0.0, 0.05);
  }
  // A full turn, give or take the first step's ramp.
  EXPECT_NEAR(turned, 2.0 * kPi, w * kDt);
  EXPECT_NEAR(keeper.pose().position.norm(), 0.0, v * kDt);
}

TEST(KeeperTest, CachedFrameStaysConsistentWithThePoseWhileTurning) {
  KeeperParams params;
  params.max_turn_deg_s = 170.0;  // up to 0.05 rad per 1/60 s step: the cached rotation's worst case
  params.accel_turn_deg_s2 = params.decel_turn_deg_s2 = 3000.0;
  Keeper keeper(params);
  keeper.place({{-4200.0, 0.0}, 3.0});
  Rng rng(9, 0);
  double max_error = 0.0;
  for (int step = 0; step < 100000; ++step) {
    // Spinning one way at up to the limit: the worst case for a drifting cached rotation.
    if (step % 50 == 0) keeper.command({rng.uniform(-20, 60), rng.uniform(-40, 40), rng.uniform(1.0, 4.0)});
    // Large steps now and then exercise the exact trigonometry branch.
    keeper.advance(step % 1000 == 999 ? 0.1 : kDt);
    const double theta = keeper.pose().theta;
    max_error = std::max({max_error, std::abs(keeper.frame().cos_theta - std::cos(theta)),
                          std::abs(keeper.frame().sin_theta - std::sin(theta))});
    ASSERT_GT(theta, -kPi);
    ASSERT_LE(theta, kPi);
    ASSERT_EQ(keeper.frame().origin.x, keeper.pose().position.x);
    ASSERT_EQ(keeper.frame().origin.y, keeper.pose().position.y);
  }
  EXPECT_LT(max_error, 1e-9);
}

TEST(KeeperTest, BlockSpreadsTheLegsThenLiesThenGetsUp) {
  const KeeperParams p;  // stand 80, block 200, spread 0.35 s, down 1.15 s, up 0.5 s
  Keeper keeper(p);
  keeper.place({{-4300.0, 0.0}, 0.0});
  EXPECT_DOUBLE_EQ(keeper.footprint().half_width_mm, p.motions.stand_half_width_mm);
  keeper.start_motion(kMotionGenuflect);
  EXPECT_STREQ(keeper.state_name(), "blocking");
  EXPECT_DOUBLE_EQ(keeper.footprint().half_width_mm, p.motions.stand_half_width_mm);
  const double dt = 1e-3;
  const double spread_end = p.motions.block_spread_s, down_end = spread_end + p.motions.block_down_s,
               up_end = down_end + p.motions.block_recover_s;
  const double extra = p.motions.block_half_width_mm - p.motions.stand_half_width_mm;
  const double guard = 2.5 * dt;  // skip samples right at a transition
  int samples = 0;
  for (int i = 1; i * dt < up_end + 0.5; ++i) {
    keeper.advance(dt);
    const double t = i * dt;
    const double w = keeper.footprint().half_width_mm;
    ASSERT_GE(w, p.motions.stand_half_width_mm - 1e-9);
    ASSERT_LE(w, p.motions.block_half_width_mm + 1e-9);
    double expected;
    std::string state;
    if (t < spread_end) {
      expected = p.motions.stand_half_width_mm + extra * t / p.motions.block_spread_s;
      state = "blocking";
    } else if (t < down_end) {
      expected = p.motions.block_half_width_mm;
      state = "down";
    } else if (t < up_end) {
      expected = p.motions.block_half_width_mm - extra * (t - down_end) / p.motions.block_recover_s;
      state = "getting_up";
    } else {
      expected = p.motions.stand_half_width_mm;
      state = "standing";
    }
    const bool near_transition = std::abs(t - spread_end) < guard || std::abs(t - down_end) < guard ||
                                 std::abs(t - up_end) < guard;
    if (near_transition) continue;
    ++samples;
    ASSERT_NEAR(w, expected, 0.01) << "t = " << t;
    ASSERT_EQ(keeper.state_name(), state) << "t = " << t;
    ASSERT_EQ(keeper.is_walking_capable(), state == "standing") << "t = " << t;
  }
  EXPECT_GT(samples, 2000);
  // Half-way through the spread the legs are half-way open.
  Keeper half(p);
  half.place({{-4300.0, 0.0}, 0.0});
  half.start_motion(kMotionGenuflect);
  half.advance(0.5 * p.motions.block_spread_s);
  EXPECT_NEAR(half.footprint().half_width_mm, 0.5 * (p.motions.stand_half_width_mm + p.motions.block_half_width_mm), 1e-9);
}

TEST(KeeperTest, BlockLastsItsTotalTimeWhateverTheStepLength) {
  const KeeperParams p;
  const double total = p.motions.block_spread_s + p.motions.block_down_s + p.motions.block_recover_s;  // 2 s
  auto time_to_stand = [&p](double dt) {
    Keeper keeper(p);
    keeper.place({{-4300.0, 0.0}, 0.0});
    keeper.start_motion(kMotionGenuflect);
    int steps = 0;
    while (!keeper.is_walking_capable() && steps < 100000) {
      keeper.advance(dt);
      ++steps;
    }
    EXPECT_DOUBLE_EQ(keeper.footprint().half_width_mm, p.motions.stand_half_width_mm) << "dt " << dt;
    return steps * dt;
  };
  for (double dt : {1.0 / 120.0, 1.0 / 30.0, 0.1}) {
    const double t = time_to_stand(dt);
    EXPECT_GE(t, total - 1e-9) << "dt " << dt;
    EXPECT_LT(t, total + dt + 1e-9) << "dt " << dt;
  }
  // Steps longer than a phase (as when the scene advances a whole frame or more at once) pass
  // through several phases: up at the first step boundary after 2 s.
  EXPECT_NEAR(time_to_stand(0.7), 2.1, 1e-9);
  EXPECT_NEAR(time_to_stand(1.3), 2.6, 1e-9);
}

TEST(KeeperTest, WalkStopsAndCommandsHaveNoEffectWhileBlocking) {
  Keeper keeper;
  keeper.place({{-4300.0, 100.0}, 0.2});
  keeper.command({60.0, 40.0, 0.3});
  for (int i = 0; i < 30; ++i) keeper.advance(kDt);
  ASSERT_TRUE(keeper.walking());
  keeper.start_motion(kMotionGenuflect);
  EXPECT_DOUBLE_EQ(keeper.velocity().x, 0.0);
  EXPECT_DOUBLE_EQ(keeper.velocity().y, 0.0);
  EXPECT_DOUBLE_EQ(keeper.velocity().theta, 0.0);
  const Pose2 at_block = keeper.pose();
  // 2 s of block motion (0.35 + 1.15 + 0.5) while the policy keeps sending walk commands.
  for (int i = 0; i < 118; ++i) {
    keeper.command({60.0, -40.0, -0.3});
    keeper.advance(kDt);
    ASSERT_FALSE(keeper.is_walking_capable()) << "step " << i;
    ASSERT_EQ(keeper.pose().position.x, at_block.position.x);
    ASSERT_EQ(keeper.pose().position.y, at_block.position.y);
    ASSERT_EQ(keeper.pose().theta, at_block.theta);
    ASSERT_EQ(keeper.velocity().x, 0.0);
    ASSERT_EQ(keeper.field_velocity().norm(), 0.0);
  }
  // A second block cannot start while the first runs.
  const double t = keeper.motion_time_s();
  const std::string m = keeper.state_name();
  keeper.start_motion(kMotionGenuflect);
  EXPECT_EQ(keeper.state_name(), m);
  EXPECT_EQ(keeper.motion_time_s(), t);
  // After the motion the keeper is up and can walk again.
  for (int i = 0; i < 6; ++i) keeper.advance(kDt);
  keeper.command({0.0, 0.0, 0.0});
  keeper.advance(kDt);
  EXPECT_TRUE(keeper.is_walking_capable());
  EXPECT_DOUBLE_EQ(keeper.footprint().half_width_mm, keeper.params().motions.stand_half_width_mm);
  keeper.command({60.0, 0.0, 0.0});
  for (int i = 0; i < 20; ++i) keeper.advance(kDt);
  EXPECT_TRUE(keeper.walking());
  EXPECT_GT((keeper.pose().position - at_block.position).norm(), 5.0);
}

TEST(KeeperTest, WalkCommandGivenWhileBlockingIsIgnored) {
  // Keeper::command is documented as "Ignored while blocking", and the scene's contact-free jumps
  // rely on a keeper that got up after a block standing still (see SceneTest,
  // UnobservedJumpDoesNotLetAKeeperWalkThroughTheBall).
  Keeper keeper;
  keeper.place({{-4300.0, 0.0}, 0.0});
  keeper.start_motion(kMotionGenuflect);
  keeper.advance(0.5);
  keeper.command({60.0, 40.0, 0.3});  // sent while the keeper lies on the ground
  EXPECT_EQ(keeper.commanded().x, 0.0);
  EXPECT_EQ(keeper.commanded().y, 0.0);
  EXPECT_EQ(keeper.commanded().theta, 0.0);
  for (int i = 0; i < 3 * 60; ++i) keeper.advance(kDt);  // up again after 2 s, then 1.5 s more
  EXPECT_TRUE(keeper.is_walking_capable());
  EXPECT_STREQ(keeper.state_name(), "standing");
  EXPECT_EQ(keeper.pose().position.x, -4300.0);
  EXPECT_EQ(keeper.pose().position.y, 0.0);
}

TEST(KeeperTest, PlaceStandsTheKeeperStillWithANormalisedHeading) {
  Keeper keeper;
  keeper.command({60.0, 0.0, 0.0});
  keeper.advance(kDt);
  keeper.place({{-4000.0, 50.0}, 2.0 * kPi + 0.25});
  EXPECT_NEAR(keeper.pose().theta, 0.25, 1e-12);
  EXPECT_NEAR(keeper.frame().cos_theta, std::cos(0.25), 1e-15);
  EXPECT_EQ(keeper.velocity().x, 0.0);
  EXPECT_EQ(keeper.commanded().x, 0.0);
  EXPECT_STREQ(keeper.state_name(), "standing");
  keeper.advance(kDt);
  EXPECT_EQ(keeper.pose().position.x, -4000.0);  // no leftover command
}

TEST(KeeperTest, ClampPositionKeepsTheFrameOrigin) {
  Keeper keeper;
  keeper.place({{-5300.0, 3800.0}, 0.0});
  keeper.clamp_position(-5200.0, 5200.0, -3700.0, 3700.0);
  EXPECT_EQ(keeper.pose().position.x, -5200.0);
  EXPECT_EQ(keeper.pose().position.y, 3700.0);
  EXPECT_EQ(keeper.frame().origin.x, -5200.0);
  EXPECT_EQ(keeper.frame().origin.y, 3700.0);
}

TEST(KeeperTest, CheckKeeperRefusesABlockNarrowerThanTheStance) {
  KeeperParams p;
  EXPECT_NO_THROW(check_keeper(p));
  p.motions.block_half_width_mm = 50.0;
  EXPECT_THROW(check_keeper(p), std::invalid_argument);
  KeeperParams q;
  q.max_turn_deg_s = -1.0;
  EXPECT_THROW(check_keeper(q), std::invalid_argument);
}

}  // namespace

namespace {

TEST(KeeperTest, WithoutASidewaysRampTheCommandIsReachedInOneStep) {
  // The nao preset: B-Human's walking engine ramps only x (accel_sideways at the range's top).
  splkeeper::sim::KeeperParams p;
  p.max_sideways_mm_s = 190.0;
  p.accel_sideways_mm_s2 = p.decel_sideways_mm_s2 = 1e5;
  splkeeper::sim::Keeper keeper(p);
  keeper.place({{-4300.0, 0.0}, 0.0});
  keeper.command({0.0, 190.0, 0.0});
  keeper.advance(1.0 / 60.0);
  EXPECT_EQ(keeper.velocity().y, 190.0);
  keeper.command({0.0, -190.0, 0.0});
  keeper.advance(1.0 / 60.0);
  EXPECT_EQ(keeper.velocity().y, 0.0);  // braking through zero stops there for the step
  keeper.advance(1.0 / 60.0);
  EXPECT_EQ(keeper.velocity().y, -190.0);
}

}  // namespace
