// The catching task (paper, Sections IV.A and V.A): observations inside Table I, the paper's
// reward against an independent implementation of the catching possibility, the outcome
// reward, and the episode start distribution.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "splkeeper/sim/scene.hpp"
#include "splkeeper/tasks/catch.hpp"

namespace {

using splkeeper::sim::BallState;
using splkeeper::sim::Pose2;
using splkeeper::sim::Rng;
using splkeeper::sim::SceneConfig;
using splkeeper::sim::Vec2;
using splkeeper::tasks::CatchConfig;
using splkeeper::tasks::CatchReward;
using splkeeper::tasks::CatchTask;
using splkeeper::tasks::kActionBlock;
using splkeeper::tasks::kActionStand;
using splkeeper::tasks::kCatchObservationHigh;
using splkeeper::tasks::kCatchObservationSize;
using splkeeper::tasks::ObservationSource;
using splkeeper::tasks::Outcome;

// The paper's catching possibility written from scratch: in the keeper's frame, the ball rolls
// towards the keeper (v_x < 0, ahead of it), the straight path reaches the keeper's y-axis
// before the constant-deceleration stop, and the crossing lies within the threshold.
// `margin` reports how far the case is from a decision boundary (relative units).
bool reference_catching_possibility(Vec2 ball, Vec2 velocity, const Pose2& keeper, double deceleration,
                                    double threshold, double* margin) {
  const double c = std::cos(keeper.theta), s = std::sin(keeper.theta);
  const Vec2 rel = ball - keeper.position;
  const double x = c * rel.x + s * rel.y, y = -s * rel.x + c * rel.y;
  const double vx = c * velocity.x + s * velocity.y, vy = -s * velocity.x + c * velocity.y;
  *margin = 1.0;
  if (std::abs(x) < 1e-3 || std::abs(vx) < 1e-3) *margin = 0.0;
  if (x < 0.0 || vx >= 0.0) return false;
  const double speed = std::sqrt(vx * vx + vy * vy);
  const double time_to_axis_path = x / -vx;           // s at constant speed; path = speed * this
  const double path = speed * time_to_axis_path;       // mm along the ray to the y-axis
  const double stop = speed * speed / (2.0 * deceleration);
  const double crossing_y = y + vy * time_to_axis_path;
  *margin = std::min({*margin, std::abs(path - stop) / stop, std::abs(std::abs(crossing_y) - threshold) / threshold});
  return path <= stop && std::abs(crossing_y) <= threshold;
}

void expect_observation_in_table_one(const float* obs) {
  for (int i = 0; i < kCatchObservationSize; ++i) {
    ASSERT_TRUE(std::isfinite(obs[i])) << i;
    ASSERT_GE(obs[i], 0.0f) << i;  // x >= 0 by Table I, |y| >= 0 as the paper uses |y|
    ASSERT_LE(obs[i], kCatchObservationHigh[i]) << i;
  }
  ASSERT_EQ(kCatchObservationHigh[0], 2750.0f);
  ASSERT_EQ(kCatchObservationHigh[2], 1500.0f);
}

TEST(CatchTaskTest, ObservationStaysInsideTableOneBounds) {
  for (int source = 0; source < 3; ++source) {
    CatchConfig config;
    config.observation_source = source;
    CatchTask task(SceneConfig{}, config);
    task.seed(3, 0);
    Rng policy(4, 0);
    float obs[kCatchObservationSize];
    int steps = 0;
    for (int episode = 0; episode < 100; ++episode) {
      task.reset(obs);
      expect_observation_in_table_one(obs);
      bool terminated = false;
      while (!terminated && steps < 100000) {
        task.step(policy.uniform() < 0.05 ? kActionBlock : kActionStand, obs, &terminated);
        expect_observation_in_table_one(obs);
        if (::testing::Test::HasFatalFailure()) return;
        ++steps;
      }
    }
    EXPECT_GT(steps, 500);
  }
}

TEST(CatchTaskTest, TrueObservationIsTheBallInTheKeeperFrame) {
  CatchConfig config;
  config.observation_source = static_cast<int>(ObservationSource::kTrue);
  CatchTask task(SceneConfig{}, config);
  task.seed(5, 0);
  float obs[kCatchObservationSize];
  int checked = 0;
  for (int episode = 0; episode < 30; ++episode) {
    task.reset(obs);
    bool terminated = false;
    while (!terminated) {
      const Pose2 keeper = task.scene().keeper().pose();
      const Vec2 before = keeper.to_local(task.scene().ball().position);
      task.step(kActionStand, obs, &terminated);
      if (terminated) break;
      const Vec2 now = keeper.to_local(task.scene().ball().position);  // a standing keeper does not move
      if (now.x > 1.0 && now.x < 2740.0 && std::abs(now.y) < 1490.0 && before.x > 1.0 && before.x < 2740.0 &&
          std::abs(before.y) < 1490.0) {
        ASSERT_NEAR(obs[0], now.x, 1e-3 * now.x + 0.01);
        ASSERT_NEAR(obs[1], before.x, 1e-3 * before.x + 0.01);
        ASSERT_NEAR(obs[2], std::abs(now.y), 1e-3 * std::abs(now.y) + 0.01);
        ASSERT_NEAR(obs[3], std::abs(before.y), 1e-3 * std::abs(before.y) + 0.01);
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 300);
}

TEST(CatchTaskTest, PaperRewardMatchesAnIndependentCatchingPossibility) {
  for (double threshold : {800.0, 1000.0, 1200.0}) {
    CatchConfig config;
    config.catching_threshold_mm = threshold;
    SceneConfig scene_config;
    CatchTask task(scene_config, config);
    task.seed(11, 0);
    Rng policy(12, 0);
    float obs[kCatchObservationSize];
    int steps = 0, possible_steps = 0, impossible_steps = 0, skipped = 0;
    int block_rewards[2] = {0, 0};  // blocks rewarded +1 / -1
    for (int episode = 0; episode < 300; ++episode) {
      task.reset(obs);
      bool terminated = false;
      while (!terminated) {
        const BallState ball = task.scene().ball();
        const Pose2 keeper = task.scene().keeper().pose();
        double margin;
        const bool possible = reference_catching_possibility(ball.position, ball.velocity, keeper,
                                                             scene_config.ball.rolling_deceleration_mm_s2, threshold,
                                                             &margin);
        const int action = policy.uniform() < 0.04 ? kActionBlock : kActionStand;
        const double reward = task.step(action, obs, &terminated);
        ++steps;
        if (margin < 1e-9) {
          ++skipped;  // a rounding hair from a decision boundary
          continue;
        }
        const double expected = ((action == kActionBlock) == possible) ? 1.0 : -1.0;
        ASSERT_EQ(reward, expected) << "episode " << episode << " threshold " << threshold << " possible " << possible;
        ASSERT_EQ(task.last_info().catching_possibility, possible);
        (possible ? possible_steps : impossible_steps) += 1;
        if (action == kActionBlock) ++block_rewards[reward > 0.0 ? 0 : 1];
      }
    }
    EXPECT_LT(skipped, steps / 1000 + 1);
    // Both kinds of state and both kinds of block verdict occur, so the comparison means something.
    EXPECT_GT(possible_steps, 500) << threshold;
    EXPECT_GT(impossible_steps, 500) << threshold;
    EXPECT_GT(block_rewards[0], 20) << threshold;
    EXPECT_GT(block_rewards[1], 20) << threshold;
  }
}

TEST(CatchTaskTest, BlockingEndsTheEpisodeWithAnOutcome) {
  CatchTask task(SceneConfig{}, CatchConfig{});
  task.seed(21, 0);
  Rng policy(22, 0);
  float obs[kCatchObservationSize];
  int outcomes[5] = {0, 0, 0, 0, 0};
  for (int episode = 0; episode < 200; ++episode) {
    task.reset(obs);
    EXPECT_FALSE(task.blocked());
    bool terminated = false;
    // Stand a random number of frames, then block.
    const int wait = static_cast<int>(policy.uniform_int(40));
    for (int i = 0; i < wait && !terminated; ++i) task.step(kActionStand, obs, &terminated);
    if (terminated) continue;
    task.step(kActionBlock, obs, &terminated);
    ASSERT_TRUE(terminated);
    EXPECT_TRUE(task.blocked());
    EXPECT_TRUE(task.last_info().blocked);
    const Outcome o = task.last_info().outcome;
    ASSERT_NE(o, Outcome::kNone);
    ++outcomes[static_cast<int>(o)];
  }
  EXPECT_GT(outcomes[static_cast<int>(Outcome::kSaved)], 0);
  EXPECT_GT(outcomes[static_cast<int>(Outcome::kGoal)], 0);
}

// A task whose episode is replaced by a hand-made shot: keeper 200 mm in front of the goal line
// facing the field, the ball 1 m in front at `lateral_mm`, kicked along -x.
void place_shot(CatchTask& task, double lateral_mm, double speed = 1500.0) {
  float obs[kCatchObservationSize];
  task.reset(obs);
  task.scene().place({{-3300.0, lateral_mm}, {0.0, 0.0}}, Pose2{{-4300.0, 0.0}, 0.0});
  task.scene().kick({-speed, 0.0});
}

CatchConfig outcome_config(double cost) {
  CatchConfig config;
  config.reward = static_cast<int>(CatchReward::kOutcome);
  config.unnecessary_block_cost = cost;
  return config;
}

// Blocks after `wait` standing frames; returns the block step's reward.
double block_after(CatchTask& task, int wait) {
  float obs[kCatchObservationSize];
  bool terminated = false;
  for (int i = 0; i < wait; ++i) {
    EXPECT_EQ(task.step(kActionStand, obs, &terminated), 0.0);  // no reward before the end
    EXPECT_FALSE(terminated);
  }
  const double reward = task.step(kActionBlock, obs, &terminated);
  EXPECT_TRUE(terminated);
  return reward;
}

TEST(CatchTaskTest, OutcomeRewardPaysSavesChargesGoalsAndNeedlessBlocks) {
  {
    // 150 mm off centre: a goal if the keeper stands, a save if it blocks: +1.
    CatchTask task(SceneConfig{}, outcome_config(0.5));
    task.seed(1, 0);
    place_shot(task, 150.0);
    EXPECT_EQ(block_after(task, 5), 1.0);
    EXPECT_EQ(task.last_info().outcome, Outcome::kSaved);
    EXPECT_TRUE(task.block_needed());
  }
  {
    // Straight at the keeper: its feet would have stopped it anyway, so the block costs.
    CatchTask task(SceneConfig{}, outcome_config(0.5));
    task.seed(1, 0);
    place_shot(task, 0.0);
    EXPECT_EQ(block_after(task, 5), -0.5);
    EXPECT_EQ(task.last_info().outcome, Outcome::kSaved);
    EXPECT_FALSE(task.block_needed());
  }
  {
    // Beyond the spread legs but inside the mouth: a goal whatever the keeper does: -1.
    CatchTask task(SceneConfig{}, outcome_config(0.5));
    task.seed(1, 0);
    place_shot(task, 450.0);
    EXPECT_EQ(block_after(task, 5), -1.0);
    EXPECT_EQ(task.last_info().outcome, Outcome::kGoal);
  }
  {
    // Wide of the goal: the block was not needed; the configured cost is charged.
    CatchTask task(SceneConfig{}, outcome_config(0.25));
    task.seed(1, 0);
    place_shot(task, 1200.0);
    EXPECT_EQ(block_after(task, 3), -0.25);
    EXPECT_EQ(task.last_info().outcome, Outcome::kWide);
    EXPECT_FALSE(task.block_needed());
  }
  {
    // Standing through a goal: -1 at the end, 0 on the way.
    CatchTask task(SceneConfig{}, outcome_config(0.5));
    task.seed(1, 0);
    place_shot(task, 450.0);
    float obs[kCatchObservationSize];
    bool terminated = false;
    double reward = 0.0;
    int steps = 0;
    while (!terminated && steps < 1000) {
      reward = task.step(kActionStand, obs, &terminated);
      if (!terminated) {
        ASSERT_EQ(reward, 0.0);
      }
      ++steps;
    }
    EXPECT_EQ(reward, -1.0);
    EXPECT_EQ(task.last_info().outcome, Outcome::kGoal);
  }
  {
    // Standing through a shot at its feet: a save, +1.
    CatchTask task(SceneConfig{}, outcome_config(0.5));
    task.seed(1, 0);
    place_shot(task, 0.0);
    float obs[kCatchObservationSize];
    bool terminated = false;
    double reward = 0.0;
    for (int steps = 0; !terminated && steps < 1000; ++steps) reward = task.step(kActionStand, obs, &terminated);
    EXPECT_EQ(reward, 1.0);
    EXPECT_EQ(task.last_info().outcome, Outcome::kSaved);
  }
}

TEST(CatchTaskTest, PaperRewardOfABlockFollowsTheCatchingPossibility) {
  // The same hand-made shots under the paper's reward: blocking a ball that comes at the keeper
  // is +1, blocking one that will stop short of it is -1.
  CatchTask towards(SceneConfig{}, CatchConfig{});
  towards.seed(1, 0);
  place_shot(towards, 150.0);
  EXPECT_EQ(block_after(towards, 0), 1.0);
  CatchTask short_shot(SceneConfig{}, CatchConfig{});
  short_shot.seed(1, 0);
  place_shot(short_shot, 150.0, 600.0);  // stops after 600 mm, 1 m away
  float obs[kCatchObservationSize];
  bool terminated = false;
  EXPECT_EQ(short_shot.step(kActionBlock, obs, &terminated), -1.0);
  EXPECT_TRUE(terminated);
  EXPECT_EQ(short_shot.last_info().outcome, Outcome::kStopped);
}

TEST(CatchTaskTest, ResetPlacesKeeperInTheGoalAreaAndBallInFront) {
  CatchConfig config;
  config.frames_before_first_decision = 0;  // see the episode as it is at the kick
  CatchTask task(SceneConfig{}, config);
  task.seed(31, 0);
  float obs[kCatchObservationSize];
  const int n = 3000;
  double sum_x = 0.0, sum_y = 0.0, sum_y2 = 0.0, sum_keeper_y = 0.0, sum_keeper_y2 = 0.0;
  double min_speed = 1e9, max_speed = 0.0;
  for (int i = 0; i < n; ++i) {
    task.reset(obs);
    const Pose2 keeper = task.scene().keeper().pose();
    const BallState ball = task.scene().ball();
    // Keeper in the goal area (600 x 2200 in front of the goal line), heading within +-90 deg.
    ASSERT_GE(keeper.position.x, -4500.0);
    ASSERT_LE(keeper.position.x, -3900.0);
    ASSERT_LE(std::abs(keeper.position.y), 1100.0);
    ASSERT_LE(std::abs(keeper.theta), 0.5 * splkeeper::sim::kPi + 1e-12);
    // Ball 800-2250 mm in front of the keeper before the lateral noise.
    const Vec2 local = keeper.to_local(ball.position);
    ASSERT_GE(local.x, 800.0 - 1e-6);
    ASSERT_LE(local.x, 2250.0 + 1e-6);
    ASSERT_GT(ball.position.x, -4500.0);  // in the field
    // Kicked towards the goal line within +-1500 mm of the goal centre, at 500-1800 mm/s.
    const double speed = ball.velocity.norm();
    ASSERT_GE(speed, 500.0 - 1e-9);
    ASSERT_LE(speed, 1800.0 + 1e-9);
    ASSERT_LT(ball.velocity.x, 0.0);
    const double target_y = ball.position.y + ball.velocity.y * (ball.position.x + 4500.0) / -ball.velocity.x;
    ASSERT_LE(std::abs(target_y), 1500.0 + 1e-6);
    min_speed = std::min(min_speed, speed);
    max_speed = std::max(max_speed, speed);
    sum_x += local.x;
    sum_y += local.y;
    sum_y2 += local.y * local.y;
    sum_keeper_y += keeper.position.y;
    sum_keeper_y2 += keeper.position.y * keeper.position.y;
    // The first observation is in Table I too.
    expect_observation_in_table_one(obs);
  }
  // Uniform distance: mean 1525 mm; lateral offset: Gaussian, sigma 150 mm, centred.
  EXPECT_NEAR(sum_x / n, 1525.0, 20.0);
  EXPECT_NEAR(sum_y / n, 0.0, 10.0);
  EXPECT_NEAR(std::sqrt(sum_y2 / n), 150.0, 10.0);
  // Keeper centred on the goal area with a 300 mm lateral spread (a bit less after clipping).
  EXPECT_NEAR(sum_keeper_y / n, 0.0, 25.0);
  EXPECT_NEAR(std::sqrt(sum_keeper_y2 / n), 300.0, 30.0);
  EXPECT_LT(min_speed, 550.0);
  EXPECT_GT(max_speed, 1750.0);
}

TEST(CatchTaskTest, KeeperWatchesTheKickBeforeItsFirstDecision) {
  CatchConfig config;
  config.observation_source = static_cast<int>(ObservationSource::kTrue);
  const SceneConfig scene_config;
  CatchTask task(scene_config, config);
  task.seed(33, 0);
  float obs[kCatchObservationSize];
  const double a = scene_config.ball.rolling_deceleration_mm_s2;
  int approaching = 0;
  for (int i = 0; i < 500; ++i) {
    task.reset(obs);
    const double t = config.frames_before_first_decision / 30.0;
    ASSERT_NEAR(task.scene().time_s(), t, 1e-9);
    // The ball has rolled freely since the kick: its kick speed was in the configured range.
    if (!task.scene().ball_touched_keeper()) {
      const double kick_speed = task.scene().ball().velocity.norm() + a * t;
      ASSERT_GE(kick_speed, config.shot_speed_min_mm_s - 1e-6);
      ASSERT_LE(kick_speed, config.shot_speed_max_mm_s + 1e-6);
    }
    // The first observation already shows the motion: the ball is closer now than a frame ago
    // whenever it rolls towards the keeper.
    const Vec2 v_local = task.scene().keeper().pose().direction_to_local(task.scene().ball().velocity);
    if (v_local.x < -100.0) {
      ASSERT_LT(obs[0], obs[1]);
      ++approaching;
    }
  }
  EXPECT_GT(approaching, 300);
}

TEST(CatchTaskTest, ShotsIncludeGoalsWideShotsAndShotsThatStopShort) {
  CatchTask task(SceneConfig{}, CatchConfig{});
  task.seed(41, 0);
  float obs[kCatchObservationSize];
  int outcomes[5] = {0, 0, 0, 0, 0};
  int on_target = 0;
  const int episodes = 400;
  for (int episode = 0; episode < episodes; ++episode) {
    task.reset(obs);
    on_target += task.shot_on_target();
    bool terminated = false;
    for (int steps = 0; !terminated && steps < 2000; ++steps) task.step(kActionStand, obs, &terminated);
    ASSERT_TRUE(terminated) << "episode " << episode;
    const Outcome o = task.last_info().outcome;
    ASSERT_NE(o, Outcome::kNone);
    ++outcomes[static_cast<int>(o)];
    // A goal needs a shot on target (the keeper only ever takes shots away).
    if (o == Outcome::kGoal) {
      EXPECT_TRUE(task.shot_on_target()) << "episode " << episode;
    }
  }
  EXPECT_GT(outcomes[static_cast<int>(Outcome::kGoal)], episodes / 20);
  EXPECT_GT(outcomes[static_cast<int>(Outcome::kWide)], episodes / 20);
  EXPECT_GT(outcomes[static_cast<int>(Outcome::kStopped)], episodes / 20);
  EXPECT_GT(outcomes[static_cast<int>(Outcome::kSaved)], 0);
  EXPECT_GT(on_target, episodes / 10);
  EXPECT_LT(on_target, episodes);
}

TEST(CatchTaskTest, SeededTasksReplayTheSameEpisodes) {
  auto play = [](std::uint64_t seed) {
    CatchTask task(SceneConfig{}, CatchConfig{});
    task.seed(seed, 0);
    float obs[kCatchObservationSize];
    std::vector<float> trace;
    for (int episode = 0; episode < 5; ++episode) {
      task.reset(obs);
      trace.insert(trace.end(), obs, obs + kCatchObservationSize);
      bool terminated = false;
      for (int i = 0; !terminated && i < 200; ++i) {
        task.step(i == 20 ? kActionBlock : kActionStand, obs, &terminated);
        trace.insert(trace.end(), obs, obs + kCatchObservationSize);
      }
    }
    return trace;
  };
  EXPECT_EQ(play(8), play(8));
  EXPECT_NE(play(8), play(9));
}

TEST(CatchTaskTest, SpecNamesTheTwoDecisionsAndTheFourOutcomes) {
  const splkeeper::tasks::TaskSpec spec = CatchTask::spec();
  ASSERT_EQ(spec.action.width, 1);
  ASSERT_EQ(spec.action.sizes[0], 2);
  EXPECT_STREQ(spec.action.choices[kActionStand], "stand");
  EXPECT_STREQ(spec.action.choices[kActionBlock], "block");
  const int block = kActionBlock, two = 2, minus_one = -1;
  EXPECT_EQ(splkeeper::tasks::first_bad_action_number(spec.action, &block), -1);
  EXPECT_EQ(splkeeper::tasks::first_bad_action_number(spec.action, &two), 0);
  EXPECT_EQ(splkeeper::tasks::first_bad_action_number(spec.action, &minus_one), 0);
  ASSERT_EQ(spec.observation.size, kCatchObservationSize);
  EXPECT_STREQ(spec.observation.names[1], "x-1");
  // Every way a shot ends, and only those: "none" is the code of an episode cut by the time limit.
  ASSERT_EQ(spec.num_outcomes, 4);
  for (int i = 0; i < spec.num_outcomes; ++i) EXPECT_NE(spec.outcomes[i], Outcome::kNone) << i;
}

}  // namespace

namespace {

TEST(CatchTaskTest, KickNoiseTurnsAndScalesTheAimedKickAsBHumansSimulatorDoes) {
  // B-Human's 2D simulator: direction sigma 7 deg, speed +-7 %; off by default.
  SceneConfig scene;
  scene.perception.percept_noise_scale = 0.0;
  CatchConfig aimed_config, noisy_config;
  noisy_config.kick_direction_sigma_deg = 7.0;
  noisy_config.kick_speed_noise = 0.07;
  CatchTask aimed(scene, aimed_config), noisy(scene, noisy_config);
  float obs[kCatchObservationSize];
  double sum2 = 0.0, lowest = 2.0, highest = 0.0;
  const int n = 2000;
  for (int e = 0; e < n; ++e) {
    aimed.seed(5, static_cast<std::uint64_t>(e));
    noisy.seed(5, static_cast<std::uint64_t>(e));
    aimed.start_episode();
    noisy.start_episode();
    const Vec2 a = aimed.scene().ball().velocity, b = noisy.scene().ball().velocity;
    ASSERT_EQ(aimed.scene().ball().position.x, noisy.scene().ball().position.x);  // same shot, aimed alike
    const double turn = std::atan2(a.x * b.y - a.y * b.x, a.x * b.x + a.y * b.y);
    sum2 += turn * turn;
    const double ratio = b.norm() / a.norm();
    lowest = std::min(lowest, ratio);
    highest = std::max(highest, ratio);
  }
  EXPECT_NEAR(std::sqrt(sum2 / n) / splkeeper::sim::kRadPerDeg, 7.0, 0.4);
  EXPECT_GE(lowest, 0.93 - 1e-12);
  EXPECT_LE(highest, 1.07 + 1e-12);
  EXPECT_LT(lowest, 0.935);
  EXPECT_GT(highest, 1.065);
  aimed.reset(obs);  // and the episode plays on from the kick as usual
}

}  // namespace
