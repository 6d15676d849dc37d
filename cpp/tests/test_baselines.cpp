// Hand-coded keepers: the paper's rule applied to the ball estimate agrees with the paper's
// reward, B-Human's catch trigger saves shots the standing feet miss, the geometric and B-Human
// positioners walk to their targets facing the ball, random baselines replay per seed, and a
// joint action and per-axis levels drive the keeper the same way.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "splkeeper/agents/agent.hpp"
#include "splkeeper/agents/catch_baselines.hpp"
#include "splkeeper/agents/position_baselines.hpp"
#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/tasks/catch.hpp"
#include "splkeeper/tasks/common.hpp"
#include "splkeeper/tasks/position.hpp"

namespace {

namespace agents = splkeeper::agents;
namespace sim = splkeeper::sim;
namespace tasks = splkeeper::tasks;

constexpr int kCatchEpisodes = 400;
constexpr int kMaxCatchDecisions = 1000;  // a safety cap; shots end long before (30 Hz decisions)
constexpr int kPositionEpisodes = 60;
constexpr int kPositionSteps = 200;       // 40 s at the paper's 0.2 s decisions

sim::SceneConfig scene_config(bool exact) {
  sim::SceneConfig config;
  if (exact) config.perception.percept_noise_scale = 0.0;
  return config;
}

tasks::CatchConfig catch_config(bool exact) {
  tasks::CatchConfig config;
  if (exact) config.observation_source = static_cast<int>(tasks::ObservationSource::kTrue);
  return config;
}

// What a run of catching episodes gave one agent.
struct CatchRun {
  double reward_sum = 0.0;         // paper reward over all decisions
  int decisions = 0;
  double later_reward_sum = 0.0;   // paper reward over the decisions after each episode's first
  int later_decisions = 0;
  int first_decision_blocks = 0;   // episodes in which the first decision was a block
  int on_target = 0;               // shots that would cross the goal line between the posts
  int saved_on_target = 0;
  std::vector<int> actions;        // every decision, in order
  std::vector<double> blocked_crossing_y_mm;  // true crossing of the keeper's y-axis, blocked shots
  std::vector<double> shot_crossing_y_mm;     // the same for every shot on target
  std::vector<bool> saved;                    // per shot on target

  double reward_per_decision() const { return reward_sum / decisions; }
  double later_reward_per_decision() const { return later_reward_sum / later_decisions; }
  double save_rate() const { return static_cast<double>(saved_on_target) / on_target; }
};

// Drives an agent through seeded catching episodes as a trainer would (start, step..., end).
// Episode e is drawn from the stream (seed, e), so every agent faces the same shots; the agent
// is seeded with agent_seed, or with seed when that is 0.
template <class Agent>
CatchRun run_catch(Agent& agent, bool exact, std::uint64_t seed, int episodes = kCatchEpisodes,
                   std::uint64_t agent_seed = 0) {
  tasks::CatchTask task(scene_config(exact), catch_config(exact));
  agent.seed(agent_seed == 0 ? seed : agent_seed, 1);
  CatchRun run;
  float obs[tasks::kCatchObservationSize];
  std::int32_t action[1];
  for (int e = 0; e < episodes; ++e) {
    task.seed(seed, static_cast<std::uint64_t>(e));
    task.reset(obs);
    agent.start(task, obs, action);
    run.first_decision_blocks += action[0] == tasks::kActionBlock;
    for (int n = 1;; ++n) {
      run.actions.push_back(action[0]);
      bool terminated = false;
      const double reward = task.step(action, obs, &terminated);
      run.reward_sum += reward;
      ++run.decisions;
      if (n > 1) {
        run.later_reward_sum += reward;
        ++run.later_decisions;
      }
      if (terminated || n >= kMaxCatchDecisions) {
        agent.end(task, reward, terminated, obs);
        break;
      }
      agent.step(task, reward, obs, action);
    }
    if (task.blocked()) run.blocked_crossing_y_mm.push_back(task.shot_crossing_y_mm());
    if (task.shot_on_target()) {
      const bool saved = task.last_info().outcome == tasks::Outcome::kSaved;
      ++run.on_target;
      run.saved_on_target += saved;
      run.shot_crossing_y_mm.push_back(task.shot_crossing_y_mm());
      run.saved.push_back(saved);
    }
  }
  return run;
}

void print_catch(const char* name, bool exact, const CatchRun& run) {
  std::printf("[ figures  ] catch %-16s %-5s reward/decision %.3f (after the first %.4f), "
              "saves %d/%d on target (%.1f %%)\n",
              name, exact ? "exact" : "noisy", run.reward_per_decision(), run.later_reward_per_decision(),
              run.saved_on_target, run.on_target, 100.0 * run.save_rate());
}

TEST(CatchBaselinesTest, ModelBasedCatchEarnsMostOfThePaperReward) {
  agents::AlwaysStand stand;
  agents::RandomCatch random;
  agents::ModelBasedCatch model;
  const CatchRun stand_run = run_catch(stand, false, 7);
  const CatchRun random_run = run_catch(random, false, 7);
  const CatchRun model_run = run_catch(model, false, 7);
  print_catch("AlwaysStand", false, stand_run);
  print_catch("RandomCatch", false, random_run);
  print_catch("ModelBasedCatch", false, model_run);
  // Measured 0.32 (stand), 0.02 (random), 0.71 (model) with B-Human's percept noise; the ball
  // model's velocity lags the true one, so it often predicts the ball to stop short of the keeper.
  EXPECT_GT(model_run.reward_per_decision(), 0.6);
  EXPECT_GT(model_run.reward_per_decision(), stand_run.reward_per_decision() + 0.3);
  EXPECT_GT(model_run.reward_per_decision(), random_run.reward_per_decision() + 0.5);
}

TEST(CatchBaselinesTest, ModelBasedCatchAgreesWithThePaperRewardUnderExactPerception) {
  agents::ModelBasedCatch model;
  const CatchRun run = run_catch(model, true, 7);
  print_catch("ModelBasedCatch", true, run);
  // The keeper watches the kick for a few frames before its first decision, so with exact
  // percepts its ball model's prediction is the reward's from the first decision on; about half
  // the shots are catchable from the start, and the rule blocks those at once.
  EXPECT_GT(run.first_decision_blocks, 0);
  EXPECT_GE(run.reward_per_decision(), 0.99);
}

TEST(CatchBaselinesTest, BHumanCatchSavesMoreShotsOnTargetThanStanding) {
  for (const bool exact : {false, true}) {
    agents::AlwaysStand stand;
    agents::BHumanCatch bhuman;
    const CatchRun stand_run = run_catch(stand, exact, 11);
    const CatchRun bhuman_run = run_catch(bhuman, exact, 11);
    print_catch("AlwaysStand", exact, stand_run);
    print_catch("BHumanCatch", exact, bhuman_run);
    ASSERT_GT(stand_run.on_target, 50);
    EXPECT_EQ(bhuman_run.on_target, stand_run.on_target) << "the same seeded shots";
    EXPECT_GT(bhuman_run.saved_on_target, stand_run.saved_on_target + stand_run.on_target / 20);
  }
}

TEST(CatchBaselinesTest, BHumanCatchBlocksOnlyShotsBetweenTheFeetAndTheBlocksReach) {
  agents::BHumanCatch bhuman;
  const CatchRun run = run_catch(bhuman, true, 13);
  const double stand_max = bhuman.config().stand_max_offset_mm;
  const double block_max = sim::SceneConfig{}.keeper.motions.block_half_width_mm;
  // With exact percepts the estimate's crossing is the true one up to a few mm of filter lag.
  constexpr double kToleranceMm = 20.0;
  ASSERT_FALSE(run.blocked_crossing_y_mm.empty());
  for (const double y : run.blocked_crossing_y_mm) {
    EXPECT_GT(std::abs(y), stand_max - kToleranceMm);
    EXPECT_LT(std::abs(y), block_max + kToleranceMm);
  }
  // Shots on target well inside that band are saved.
  int in_band = 0, saved = 0;
  for (std::size_t i = 0; i < run.shot_crossing_y_mm.size(); ++i) {
    const double y = std::abs(run.shot_crossing_y_mm[i]);
    if (y < stand_max + kToleranceMm || y > block_max - kToleranceMm) continue;
    ++in_band;
    saved += run.saved[i];
  }
  ASSERT_GT(in_band, 10);
  EXPECT_GE(saved, 0.9 * in_band) << saved << " of " << in_band;
}

TEST(CatchBaselinesTest, AlwaysBlockBlocksAtTheFirstDecision) {
  agents::AlwaysBlock block;
  const CatchRun run = run_catch(block, false, 3, 50);
  EXPECT_EQ(run.first_decision_blocks, 50);
  EXPECT_EQ(run.decisions, 50) << "each episode ends with its first decision";
  EXPECT_EQ(static_cast<int>(run.blocked_crossing_y_mm.size()), 50);
}

TEST(CatchBaselinesTest, AlwaysStandNeverBlocks) {
  agents::AlwaysStand stand;
  const CatchRun run = run_catch(stand, false, 3, 50);
  EXPECT_TRUE(run.blocked_crossing_y_mm.empty());
  for (const int a : run.actions) EXPECT_EQ(a, tasks::kActionStand);
}

TEST(CatchBaselinesTest, RandomCatchBlocksWithItsProbabilityAndReplaysPerSeed) {
  agents::RandomCatch a, b, c;
  const CatchRun run_a = run_catch(a, false, 21);
  const CatchRun run_b = run_catch(b, false, 21);
  EXPECT_EQ(run_a.actions, run_b.actions);
  // Another agent seed on the same shots gives other decisions.
  const CatchRun run_c = run_catch(c, false, 21, kCatchEpisodes, 22);
  EXPECT_NE(run_a.actions, run_c.actions);
  // First decisions block about half the time with the default probability.
  const double block_rate = static_cast<double>(run_a.first_decision_blocks) / kCatchEpisodes;
  EXPECT_NEAR(block_rate, 0.5, 0.08);
  // The probability's extremes are AlwaysStand and AlwaysBlock.
  agents::RandomCatch never(agents::RandomCatchConfig{0.0}), always(agents::RandomCatchConfig{1.0});
  EXPECT_EQ(run_catch(never, false, 5, 30).first_decision_blocks, 0);
  EXPECT_EQ(run_catch(always, false, 5, 30).first_decision_blocks, 30);
  EXPECT_THROW(agents::RandomCatch(agents::RandomCatchConfig{1.5}), std::invalid_argument);
}

// What a run of positioning episodes gave one agent, measured on the true scene at each end.
struct PositionRun {
  double mean_episode_reward = 0.0;          // mean over episodes of the mean reward per step
  double max_distance_to_paper_target_mm = 0.0;  // |R - P| at the end, P from the true ball
  double max_distance_to_own_target_mm = 0.0;    // |R - agent's target| at the end
  double max_ball_bearing_deg = 0.0;         // |bearing of the true ball| at the end
  double min_in_front_mm = 1e9;              // keeper x - goal line x at the end
  double max_in_front_mm = -1e9;
  std::vector<int> actions;                  // every action element, in order
  std::vector<sim::Pose2> final_poses;
};

// Drives an agent through seeded positioning episodes as a trainer would. `own_target(agent,
// task)` gives the agent's target point (field frame) for the end-of-episode distance.
template <class Agent, class OwnTarget>
PositionRun run_position(Agent& agent, bool exact, bool joint, std::uint64_t seed, OwnTarget own_target,
                         int episodes = kPositionEpisodes, int steps = kPositionSteps) {
  tasks::PositionTask task(scene_config(exact), tasks::PositionConfig{}, joint);
  agent.seed(seed, 1);
  PositionRun run;
  float obs[tasks::kPositionObservationSize];
  std::int32_t action[tasks::kPositionAxes];
  for (int e = 0; e < episodes; ++e) {
    task.seed(seed, static_cast<std::uint64_t>(e));
    task.reset(obs);
    agent.start(task, obs, action);
    double reward_sum = 0.0;
    int n = 1;
    for (;; ++n) {
      run.actions.insert(run.actions.end(), action, action + task.action_width());
      bool terminated = false;
      const double reward = task.step(action, obs, &terminated);
      reward_sum += reward;
      if (terminated || n >= steps) {
        agent.end(task, reward, terminated, obs);
        break;
      }
      agent.step(task, reward, obs, action);
    }
    run.mean_episode_reward += reward_sum / n / episodes;
    const sim::Scene& scene = task.scene();
    const sim::Pose2& pose = scene.keeper().pose();
    run.final_poses.push_back(pose);
    run.max_distance_to_paper_target_mm =
        std::max(run.max_distance_to_paper_target_mm, (task.true_geometry().target_point - pose.position).norm());
    run.max_distance_to_own_target_mm =
        std::max(run.max_distance_to_own_target_mm, (own_target(agent, task) - pose.position).norm());
    const sim::Vec2 ball_local = scene.keeper().frame().to_local(scene.ball().position);
    const double bearing_deg = std::abs(ball_local.angle()) * sim::kDegPerRad;
    run.max_ball_bearing_deg = std::max(run.max_ball_bearing_deg, bearing_deg);
    const double in_front = pose.position.x - scene.field().goal_line_x();
    run.min_in_front_mm = std::min(run.min_in_front_mm, in_front);
    run.max_in_front_mm = std::max(run.max_in_front_mm, in_front);
  }
  return run;
}

const auto kGeometricTarget = [](const agents::GeometricPosition&, const tasks::PositionTask& task) {
  return agents::GeometricPosition::target_point(task);
};
const auto kBHumanTarget = [](const agents::BHumanPosition& agent, const tasks::PositionTask& task) {
  return agent.target_point(task);
};
// The random baseline has no target of its own; its distance is measured to the paper's P.
const auto kNoTarget = [](const agents::RandomPosition&, const tasks::PositionTask& task) {
  return task.true_geometry().target_point;
};

void print_position(const char* name, bool exact, const PositionRun& run) {
  std::printf("[ figures  ] position %-17s %-5s reward/step %.3f, end: |R-P| <= %.0f mm, |R-own target| <= %.0f mm, "
              "|ball bearing| <= %.1f deg, [%.0f, %.0f] mm in front of the goal line\n",
              name, exact ? "exact" : "noisy", run.mean_episode_reward, run.max_distance_to_paper_target_mm,
              run.max_distance_to_own_target_mm, run.max_ball_bearing_deg, run.min_in_front_mm, run.max_in_front_mm);
}

TEST(PositionBaselinesTest, GeometricPositionBeatsRandomAndReachesThePaperTarget) {
  for (const bool exact : {false, true}) {
    agents::RandomPosition random;
    agents::GeometricPosition geometric;
    const PositionRun random_run = run_position(random, exact, true, 5, kNoTarget);
    const PositionRun geometric_run = run_position(geometric, exact, true, 5, kGeometricTarget);
    print_position("RandomPosition", exact, random_run);
    print_position("GeometricPosition", exact, geometric_run);
    // Measured -0.10 (random) and 0.76 (geometric) per step over 200-step episodes.
    EXPECT_GT(geometric_run.mean_episode_reward, random_run.mean_episode_reward + 0.5);
    EXPECT_GT(geometric_run.mean_episode_reward, 0.6);
    if (exact) {
      EXPECT_LT(geometric_run.max_distance_to_paper_target_mm, 100.0);
      EXPECT_LT(geometric_run.max_ball_bearing_deg, 10.0);
    } else {
      // The target moves with the estimate's noise; the keeper still ends near the true one.
      EXPECT_LT(geometric_run.max_distance_to_paper_target_mm, 150.0);
      EXPECT_LT(geometric_run.max_ball_bearing_deg, 15.0);
    }
  }
}

TEST(PositionBaselinesTest, BHumanPositionEndsInItsBandInFrontOfTheGoalFacingTheBall) {
  for (const bool exact : {false, true}) {
    agents::BHumanPosition bhuman;
    const PositionRun run = run_position(bhuman, exact, false, 9, kBHumanTarget);
    print_position("BHumanPosition", exact, run);
    // Up to the walk controller's dead band (the nearest level is zero within 5 mm per axis at
    // the default gain, about 7 mm in the field frame) and the estimate's noise.
    const double tolerance = exact ? 10.0 : 20.0;
    EXPECT_GT(run.min_in_front_mm, bhuman.config().min_distance_from_goal_line_mm - tolerance);
    EXPECT_LT(run.max_in_front_mm, bhuman.config().max_distance_from_goal_line_mm + tolerance);
    EXPECT_LT(run.max_distance_to_own_target_mm, exact ? 10.0 : 50.0);
    EXPECT_LT(run.max_ball_bearing_deg, exact ? 5.0 : 10.0);
  }
}

TEST(PositionBaselinesTest, BHumanTargetSpansTheOpeningAngleWithTheBlock) {
  const sim::Field field{};
  const agents::BHumanPosition bhuman;
  const double line_x = field.goal_line_x(), post_y = field.post_y();
  // A central ball 500 mm out: theta = 2 atan(800 / 500), d = r / sin(theta / 2) from the ball,
  // which lies inside the 200-450 mm band.
  const sim::Vec2 close_ball{line_x + 500.0, 0.0};
  const double theta = 2.0 * std::atan(post_y / 500.0);
  const sim::Vec2 close_target = bhuman.target_point(field, close_ball);
  EXPECT_NEAR(close_target.y, 0.0, 1e-9);
  EXPECT_NEAR(close_ball.x - close_target.x, 200.0 / std::sin(0.5 * theta), 1e-6);
  // A far central ball: the block would stand far out; the keeper stays 450 mm in front.
  const sim::Vec2 far_target = bhuman.target_point(field, {line_x + 3000.0, 0.0});
  EXPECT_NEAR(far_target.x, line_x + 450.0, 1e-9);
  EXPECT_NEAR(far_target.y, 0.0, 1e-9);
  // A ball to the side: the target lies on the bisector, seeing both posts under equal angles.
  const sim::Vec2 side_ball{line_x + 1200.0, 900.0};
  const sim::Vec2 side_target = bhuman.target_point(field, side_ball);
  const sim::Vec2 to_target = side_target - side_ball;
  const double to_left = sim::normalize_angle((sim::Vec2{line_x, post_y} - side_ball).angle() - to_target.angle());
  const double to_right = sim::normalize_angle(to_target.angle() - (sim::Vec2{line_x, -post_y} - side_ball).angle());
  EXPECT_NEAR(to_left, to_right, 1e-9);
  EXPECT_GE(side_target.x, line_x + 200.0 - 1e-9);
  EXPECT_LE(side_target.x, line_x + 450.0 + 1e-9);
  EXPECT_GT(side_target.y, 0.0) << "the keeper shifts towards the ball's side";
}

TEST(PositionBaselinesTest, NearestLevelsPickTheClosestCommandPerAxis) {
  tasks::PositionTask task(scene_config(true), tasks::PositionConfig{}, false);
  // Paper levels: vx -20..60 mm/s, vy -40..40 mm/s, vtheta -20..20 deg/s, 5 each.
  int levels[tasks::kPositionAxes];
  agents::nearest_levels(task, {0.0, 0.0, 0.0}, levels);
  const sim::WalkVelocity still = task.command_of(levels);
  EXPECT_EQ(still.x, 0.0);
  EXPECT_EQ(still.y, 0.0);
  EXPECT_EQ(still.theta, 0.0);
  agents::nearest_levels(task, {1000.0, -1000.0, 10.0}, levels);
  EXPECT_EQ(levels[0], 4);  // fastest forward
  EXPECT_EQ(levels[1], 0);  // fastest to the right
  EXPECT_EQ(levels[2], 4);  // fastest counter-clockwise
  agents::nearest_levels(task, {29.0, 11.0, -12.0 * sim::kRadPerDeg}, levels);
  const sim::WalkVelocity near = task.command_of(levels);
  EXPECT_DOUBLE_EQ(near.x, 20.0);
  EXPECT_DOUBLE_EQ(near.y, 20.0);
  EXPECT_NEAR(near.theta, -10.0 * sim::kRadPerDeg, 1e-12);
}

TEST(PositionBaselinesTest, JointAndPerAxisActionsDriveTheKeeperAlike) {
  agents::GeometricPosition joint_agent, axis_agent;
  const PositionRun joint_run = run_position(joint_agent, false, true, 17, kGeometricTarget, 5);
  const PositionRun axis_run = run_position(axis_agent, false, false, 17, kGeometricTarget, 5);
  tasks::PositionTask splitter(scene_config(false), tasks::PositionConfig{}, true);
  ASSERT_EQ(axis_run.actions.size(), 3 * joint_run.actions.size());
  for (std::size_t i = 0; i < joint_run.actions.size(); ++i) {
    int levels[tasks::kPositionAxes];
    splitter.split_joint(joint_run.actions[i], levels);
    for (int a = 0; a < tasks::kPositionAxes; ++a) ASSERT_EQ(levels[a], axis_run.actions[3 * i + a]) << "step " << i;
  }
  for (std::size_t e = 0; e < joint_run.final_poses.size(); ++e) {
    EXPECT_EQ(joint_run.final_poses[e].position.x, axis_run.final_poses[e].position.x);
    EXPECT_EQ(joint_run.final_poses[e].position.y, axis_run.final_poses[e].position.y);
    EXPECT_EQ(joint_run.final_poses[e].theta, axis_run.final_poses[e].theta);
  }
  // The random baseline draws the same levels whichever way they are written.
  agents::RandomPosition joint_random, axis_random;
  const PositionRun joint_random_run = run_position(joint_random, false, true, 17, kNoTarget, 2, 50);
  const PositionRun axis_random_run = run_position(axis_random, false, false, 17, kNoTarget, 2, 50);
  ASSERT_EQ(axis_random_run.actions.size(), 3 * joint_random_run.actions.size());
  for (std::size_t i = 0; i < joint_random_run.actions.size(); ++i) {
    int levels[tasks::kPositionAxes];
    splitter.split_joint(joint_random_run.actions[i], levels);
    for (int a = 0; a < tasks::kPositionAxes; ++a) ASSERT_EQ(levels[a], axis_random_run.actions[3 * i + a]);
  }
}

TEST(PositionBaselinesTest, RandomPositionReplaysPerSeedAndCoversEveryLevel) {
  agents::RandomPosition a, b;
  const PositionRun run_a = run_position(a, false, false, 23, kNoTarget, 3, 100);
  const PositionRun run_b = run_position(b, false, false, 23, kNoTarget, 3, 100);
  EXPECT_EQ(run_a.actions, run_b.actions);
  EXPECT_EQ(run_a.final_poses.back().position.x, run_b.final_poses.back().position.x);
  agents::RandomPosition c;
  const PositionRun run_c = run_position(c, false, false, 24, kNoTarget, 3, 100);
  EXPECT_NE(run_a.actions, run_c.actions);
  int counts[5] = {};
  for (const int level : run_a.actions) {
    ASSERT_GE(level, 0);
    ASSERT_LT(level, 5);
    ++counts[level];
  }
  for (const int count : counts) EXPECT_GT(count, static_cast<int>(run_a.actions.size()) / 10);
}

}  // namespace
