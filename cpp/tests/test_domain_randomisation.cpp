// Opt-in domain randomisation: per episode the world's rolling deceleration and a factor on the
// world's percept deviations are drawn from their ranges, while the keeper's model (its filter,
// the catching possibility, the baselines' predictions) keeps the nominal deceleration and the
// filter its assumed covariance; off (the default) draws nothing.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "splkeeper/sim/perception.hpp"
#include "splkeeper/sim/rng.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/tasks/catch.hpp"
#include "splkeeper/tasks/keeper.hpp"

namespace {

using splkeeper::sim::BallState;
using splkeeper::sim::Pose2;
using splkeeper::sim::Scene;
using splkeeper::sim::SceneConfig;
using splkeeper::sim::Vec2;

SceneConfig randomised(double decel_low = 250.0, double decel_high = 400.0, double noise_low = 0.5,
                       double noise_high = 1.5) {
  SceneConfig c;
  c.ball.world_deceleration_min_mm_s2 = decel_low;
  c.ball.world_deceleration_max_mm_s2 = decel_high;
  c.perception.world_noise_scale_min = noise_low;
  c.perception.world_noise_scale_max = noise_high;
  return c;
}

const Pose2 kKeeper{{-4300.0, 0.0}, 0.0};

bool same_rng(const Scene& a, const Scene& b) {
  const splkeeper::sim::Rng::State sa = a.rng().state(), sb = b.rng().state();
  return std::memcmp(&sa, &sb, sizeof sa) == 0;
}

TEST(DomainRandomisationTest, EachEpisodeDrawsItsWorldWithinTheRangesWhileTheModelKeepsItsValues) {
  Scene scene(randomised());
  scene.seed(3, 0);
  std::set<double> decelerations, factors;
  double low = 1e9, high = 0.0;
  for (int episode = 0; episode < 500; ++episode) {
    scene.place({{-2000.0, 0.0}, {}}, kKeeper);
    const double d = scene.world_physics().deceleration(), f = scene.perception().noise_factor();
    ASSERT_GE(d, 250.0);
    ASSERT_LE(d, 400.0);
    ASSERT_GE(f, 0.5);
    ASSERT_LE(f, 1.5);
    decelerations.insert(d);
    factors.insert(f);
    low = std::min(low, d), high = std::max(high, d);
    // The keeper's model: the rolling it predicts with, its filter's prediction.
    ASSERT_EQ(scene.physics().deceleration(), 300.0);
    ASSERT_EQ(scene.perception().constants().deceleration_mm_s2, 300.0);
  }
  EXPECT_EQ(decelerations.size(), 500u);
  EXPECT_EQ(factors.size(), 500u);
  EXPECT_LT(low, 260.0);  // the whole range is used
  EXPECT_GT(high, 390.0);
}

TEST(DomainRandomisationTest, TheWorldsBallStopsAtItsOwnDecelerationAndTheModelPredictsWithTheNominal) {
  Scene scene(randomised());
  scene.seed(8, 1);
  const double v = 1500.0;  // away from the goal: rolls free to its stop, inside the field
  int differing = 0;
  for (int episode = 0; episode < 20; ++episode) {
    const BallState start{{-2000.0, 100.0}, {v, 0.0}};
    scene.place(start, kKeeper);
    const double d = scene.world_physics().deceleration();
    for (int frame = 0; frame < 400 && scene.ball().velocity.squared_norm() > 0.0; ++frame) scene.step_frames(1);
    ASSERT_EQ(scene.ball().velocity.squared_norm(), 0.0);
    // v^2 / (2 d), recomputed here, and the model's prediction v^2 / (2 * 300).
    EXPECT_NEAR(scene.ball().position.x - start.position.x, v * v / (2.0 * d), 1e-6) << "d = " << d;
    EXPECT_DOUBLE_EQ(scene.physics().stop_point(start).x - start.position.x, v * v / 600.0);
    differing += std::abs(v * v / (2.0 * d) - v * v / 600.0) > 100.0;
  }
  EXPECT_GT(differing, 10);  // most draws put the world's stop far from the model's
}

TEST(DomainRandomisationTest, OffOrAPointRangeDrawsNothing) {
  // Off (the default), an explicit off, and point ranges: the scene's generator advances as
  // without randomisation; a point range sets the value.
  SceneConfig explicit_off = randomised(0.0, 0.0, 1.0, 1.0);
  SceneConfig point = randomised(350.0, 350.0, 0.7, 0.7);
  Scene plain{SceneConfig{}}, off(explicit_off), fixed(point), wide(randomised());
  const BallState ball{{-2500.0, 200.0}, {-900.0, 30.0}};
  for (Scene* s : {&plain, &off, &fixed, &wide}) {
    s->seed(5, 2);
    s->place(ball, kKeeper);
  }
  EXPECT_TRUE(same_rng(plain, off));
  EXPECT_TRUE(same_rng(plain, fixed));
  EXPECT_FALSE(same_rng(plain, wide));
  EXPECT_EQ(plain.world_physics().deceleration(), 300.0);
  EXPECT_EQ(fixed.world_physics().deceleration(), 350.0);
  EXPECT_EQ(fixed.perception().noise_factor(), 0.7);
  for (int frame = 0; frame < 60; ++frame) {
    plain.step_frames(1);
    off.step_frames(1);
  }
  EXPECT_EQ(std::memcmp(&plain.ball(), &off.ball(), sizeof(BallState)), 0);
  EXPECT_EQ(std::memcmp(&plain.perception().state(), &off.perception().state(),
                        sizeof(splkeeper::sim::PerceptionState)),
            0);
}

TEST(DomainRandomisationTest, BadRangesAreRefusedByName) {
  auto refused = [](const SceneConfig& c, const char* key) {
    SceneConfig copy = c;
    try {
      splkeeper::sim::check_scene_config(copy);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).find(key) != std::string::npos;
    }
    return false;
  };
  EXPECT_TRUE(refused(randomised(400.0, 250.0), "ball.world_deceleration_max_mm_s2"));
  EXPECT_TRUE(refused(randomised(350.0, 0.0), "ball.world_deceleration_max_mm_s2"));  // 0: the model's 300
  EXPECT_TRUE(refused(randomised(0.5, 400.0), "ball.world_deceleration_min_mm_s2"));
  EXPECT_TRUE(refused(randomised(250.0, 400.0, 1.5, 0.5), "perception.world_noise_scale_max"));
  for (SceneConfig fine : {randomised(), randomised(250.0, 0.0), randomised(0.0, 400.0), randomised(0.0, 0.0, 1.0, 1.0)})
    EXPECT_NO_THROW(splkeeper::sim::check_scene_config(fine));
}

TEST(DomainRandomisationTest, AnEndAtZeroIsTheModelsValue) {
  // Each end can be set alone (the CLI checks each --set alone): the other end is the model's.
  for (const auto& [low, high] : {std::pair{250.0, 0.0}, std::pair{0.0, 400.0}}) {
    Scene scene(randomised(low, high));
    scene.seed(2, 0);
    double seen_low = 1e9, seen_high = 0.0;
    for (int episode = 0; episode < 200; ++episode) {
      scene.place({{-2000.0, 0.0}, {}}, kKeeper);
      seen_low = std::min(seen_low, scene.world_physics().deceleration());
      seen_high = std::max(seen_high, scene.world_physics().deceleration());
    }
    EXPECT_GE(seen_low, low > 0.0 ? low : 300.0);
    EXPECT_LE(seen_high, high > 0.0 ? high : 300.0);
    EXPECT_GT(seen_high - seen_low, 0.9 * (low > 0.0 ? 300.0 - low : high - 300.0));
  }
}

// Percept errors of a ball resting 2 m ahead of the keeper over `frames` frames: their standard
// deviations along the ray (x) and across it (y), mm.
std::pair<double, double> percept_spread(Scene& scene, int frames) {
  double sx = 0.0, sxx = 0.0, sy = 0.0, syy = 0.0;
  for (int i = 0; i < frames; ++i) {
    scene.step_frames(1);
    const Vec2 e = scene.perception().last_percept() - scene.ball().position;
    sx += e.x, sxx += e.x * e.x, sy += e.y, syy += e.y * e.y;
  }
  const double n = frames;
  return {std::sqrt(sxx / n - (sx / n) * (sx / n)), std::sqrt(syy / n - (sy / n) * (sy / n))};
}

TEST(DomainRandomisationTest, ThePerceptSpreadScalesWithTheEpisodesFactorAndTheFilterAssumesTheNominal) {
  const double distance = 2000.0;
  const BallState ball{{kKeeper.position.x + distance, 0.0}, {}};
  const splkeeper::sim::PerceptNoise nominal = splkeeper::sim::percept_sigma(SceneConfig{}.perception, distance, false);
  Scene scene(randomised());
  scene.seed(13, 0);
  Scene off{SceneConfig{}};
  double low = 2.0, high = 0.0;  // the factors seen
  for (int episode = 0; episode < 16; ++episode) {
    scene.place(ball, kKeeper);
    off.seed(13, static_cast<std::uint64_t>(episode) + 1);
    off.place(ball, kKeeper);
    // The filter starts from the nominal covariance (the paper's filter assumes the world's
    // model, without the episode's factor).
    EXPECT_EQ(scene.perception().state().model.p00, off.perception().state().model.p00);
    EXPECT_EQ(scene.perception().state().model.p11, off.perception().state().model.p11);
    const double f = scene.perception().noise_factor();
    const auto [radial, lateral] = percept_spread(scene, 3000);
    // About 1.3 % standard error at 3000 frames: 6 % fails a factor ignored beyond 0.94-1.06.
    EXPECT_NEAR(radial / (f * nominal.radial_mm), 1.0, 0.06) << "factor " << f;
    EXPECT_NEAR(lateral / (f * nominal.lateral_mm), 1.0, 0.06) << "factor " << f;
    low = std::min(low, f), high = std::max(high, f);
  }
  EXPECT_LT(low, 0.75);  // factors the test tells from 1
  EXPECT_GT(high, 1.25);
}

TEST(DomainRandomisationTest, AFreeRollFrameRollsAtTheLanesDeceleration) {
  // The lanes' frame takes the deceleration from the lane state (FreeRollState): with the
  // episode's value it is the scene's own frame, bit for bit.
  Scene scene(randomised());
  scene.seed(4, 0);
  int frames = 0;
  for (int episode = 0; episode < 20; ++episode) {
    scene.place({{-2500.0, 0.0}, {-700.0, 250.0}}, Pose2{{-4300.0, -800.0}, 0.0});
    const splkeeper::sim::FreeRollConstants k = scene.free_roll_constants();
    for (int frame = 0; frame < 60; ++frame) {
      const Scene::FreeRollState s = scene.free_roll_state();
      ASSERT_EQ(s.deceleration_mm_s2, scene.world_physics().deceleration());
      BallState next;
      double events;
      const double free = splkeeper::sim::free_roll_frame(k, s.deceleration_mm_s2, scene.keeper().frame(), s.ball,
                                                          next, events);
      scene.step_frames(1, false);
      if (free == 0.0) break;
      ++frames;
      ASSERT_EQ(std::memcmp(&next, &scene.ball(), sizeof(BallState)), 0) << "episode " << episode;
    }
  }
  EXPECT_GT(frames, 500);
}

TEST(DomainRandomisationTest, TheCatchAndKeeperTasksEpisodesAreRandomised) {
  // Both tasks build their episodes with Scene::place: the world varies per episode, the
  // keeper's model (its rolling, the catching possibility's) stays nominal.
  splkeeper::tasks::CatchTask catcher(randomised(), splkeeper::tasks::CatchConfig{});
  splkeeper::tasks::KeeperTask keeper(randomised(), splkeeper::tasks::KeeperConfig{}, false);
  catcher.seed(1, 0);
  keeper.seed(1, 0);
  std::vector<float> obs(
      std::max(splkeeper::tasks::kCatchObservationSize, splkeeper::tasks::kKeeperObservationSize));
  std::set<double> catch_worlds, keeper_worlds;
  for (int episode = 0; episode < 30; ++episode) {
    catcher.reset(obs.data());
    keeper.reset(obs.data());
    for (const Scene* s : {&catcher.scene(), &keeper.scene()}) {
      ASSERT_GE(s->world_physics().deceleration(), 250.0);
      ASSERT_LE(s->world_physics().deceleration(), 400.0);
      ASSERT_EQ(s->physics().deceleration(), 300.0);
    }
    catch_worlds.insert(catcher.scene().world_physics().deceleration());
    keeper_worlds.insert(keeper.scene().world_physics().deceleration());
  }
  EXPECT_EQ(catch_worlds.size(), 30u);
  EXPECT_EQ(keeper_worlds.size(), 30u);
}

}  // namespace
