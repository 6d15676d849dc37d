// The Catch batch env's lanes: a free roll (sim::free_roll_frame) is exactly the scene's own
// frame, the lanes step a free roll with the bits of the task stepped alone on each instruction
// set this CPU runs, and a scene handed back by the lanes is the scene stepped alone.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "splkeeper/sim/rng.hpp"
#include "splkeeper/sim/scene.hpp"
#include "splkeeper/tasks/catch.hpp"
#include "splkeeper/tasks/catch_lanes.hpp"
#include "lane_testing.hpp"

namespace {

using splkeeper_tests::same_bits;
using splkeeper_tests::seeded_tasks;

using splkeeper::sim::BallState;
using splkeeper::sim::Pose2;
using splkeeper::sim::Rng;
using splkeeper::sim::Scene;
using splkeeper::sim::SceneConfig;
using splkeeper::tasks::CatchConfig;
using splkeeper::tasks::CatchLanes;
using splkeeper::tasks::CatchTask;
using splkeeper::tasks::kActionBlock;
using splkeeper::tasks::kActionStand;
using splkeeper::tasks::kCatchObservationSize;

bool same_scene_state(const Scene& a, const Scene& b) {
  const Scene::FreeRollState sa = a.free_roll_state(), sb = b.free_roll_state();
  return same_bits(sa.ball, sb.ball) && same_bits(sa.time_s, sb.time_s) &&
         same_bits(sa.keeper_motion_time_s, sb.keeper_motion_time_s) &&
         same_bits(a.perception().state().model, b.perception().state().model) &&
         same_bits(a.perception().state().memory, b.perception().state().memory) &&
         a.ball_touched_keeper() == b.ball_touched_keeper() && same_bits(a.rng().state(), b.rng().state());
}

TEST(FreeRollFrameTest, AFreeRollIsTheScenesOwnFrameAndMostShotFramesAreFree) {
  // Balls rolled at standing keepers from everywhere in front of the goal, some straight at
  // them, some at the posts: wherever free_roll_frame says free, the scene's frame gives the same
  // ball and events; the frames it refuses include every contact.
  const SceneConfig config;
  Rng rng(11, 0);
  int free_frames = 0, other_frames = 0, contacts = 0;
  for (int shot = 0; shot < 400; ++shot) {
    Scene scene(config);
    const Pose2 keeper{{rng.uniform(-4400.0, -3600.0), rng.uniform(-800.0, 800.0)}, rng.uniform(-0.5, 0.5)};
    const splkeeper::sim::Vec2 ball{rng.uniform(-3500.0, -1500.0), rng.uniform(-1500.0, 1500.0)};
    const splkeeper::sim::Vec2 target = shot % 3 == 0 ? keeper.position
                                                      : splkeeper::sim::Vec2{-4500.0, rng.uniform(-900.0, 900.0)};
    const splkeeper::sim::Vec2 d = target - ball;
    scene.place({ball, d * (rng.uniform(600.0, 2500.0) / d.norm())}, keeper);
    const splkeeper::sim::FreeRollConstants k = scene.free_roll_constants();
    for (int frame = 0; frame < 150; ++frame) {
      ASSERT_TRUE(scene.keeper_stands_still());
      const BallState before = scene.ball();
      const splkeeper::sim::RobotFrame& f = scene.keeper().frame();
      BallState next;
      double events;
      const double free =
          splkeeper::sim::free_roll_frame(k, scene.world_physics().deceleration(), f, before, next, events);
      const double nx = next.position.x, ny = next.position.y, nvx = next.velocity.x, nvy = next.velocity.y;
      const std::uint32_t scene_events = scene.step_frames(1, false);
      if (scene_events & splkeeper::sim::kEventBallTouchedKeeper) {
        ++contacts;
        EXPECT_EQ(free, 0.0) << "shot " << shot << " frame " << frame << ": a contact passed as a free roll";
      }
      if (free != 0.0) {
        ++free_frames;
        const BallState after = scene.ball();
        ASSERT_TRUE(same_bits(after.position.x, nx) && same_bits(after.position.y, ny) &&
                    same_bits(after.velocity.x, nvx) && same_bits(after.velocity.y, nvy))
            << "shot " << shot << " frame " << frame;
        ASSERT_EQ(static_cast<std::uint32_t>(events), scene_events) << "shot " << shot << " frame " << frame;
      } else {
        ++other_frames;
      }
      if (scene_events & (splkeeper::sim::kEventBallStopped | splkeeper::sim::kEventBallOut |
                          splkeeper::sim::kEventBallInGoal))
        break;
    }
  }
  EXPECT_GT(contacts, 50);
  EXPECT_GT(free_frames, 10 * other_frames);
}

class CatchLanesTest : public ::testing::TestWithParam<splkeeper::sim::LaneIsa> {};

TEST_P(CatchLanesTest, EveryLaneStepsAsItsTaskAlone) {
  const splkeeper::sim::LaneIsa isa = GetParam();
  const int n = 21;  // not a multiple of any vector width
  for (int source = 0; source < 3; ++source) {
    for (int previous = 0; previous < 2; ++previous) {
      CatchConfig config;
      config.observation_source = source;
      config.previous_position = previous;
      std::vector<CatchTask> alone = seeded_tasks<CatchTask>(n, 3, SceneConfig{}, config);
      std::vector<CatchTask> laned = seeded_tasks<CatchTask>(n, 3, SceneConfig{}, config);
      CatchLanes lanes;
      lanes.resize(n, laned[0]);
      std::vector<float> obs_alone(n * kCatchObservationSize), obs_laned(n * kCatchObservationSize);
      std::vector<char> in_lanes(n, 0);
      int lane_steps = 0;
      for (int i = 0; i < n; ++i) {
        alone[i].reset(&obs_alone[i * kCatchObservationSize]);
        laned[i].reset(&obs_laned[i * kCatchObservationSize]);
        in_lanes[i] = lanes.adopt(i, laned[i]);
      }
      for (int step = 0; step < 40; ++step) {
        lanes.prepare(n, nullptr, 0, isa);
        std::vector<char> here(n, 0);
        for (int i = 0; i < n; ++i) {
          here[i] = in_lanes[i] && lanes.steps(i, &kActionStand);
          lanes.set_stepping(i, here[i]);
          if (!here[i] && in_lanes[i]) {
            lanes.release(i, laned[i]);  // before run, which runs every lane
            in_lanes[i] = 0;
          }
        }
        lanes.run(n, obs_laned.data(), isa);
        for (int i = 0; i < n; ++i) {
          bool t_alone = false, t_laned = false, released = true;
          float* row = &obs_laned[i * kCatchObservationSize];
          const double r_alone = alone[i].step(kActionStand, &obs_alone[i * kCatchObservationSize], &t_alone);
          double r_laned;
          if (here[i] && lanes.going_on()[i] != 0.0) {
            ++lane_steps;
            r_laned = lanes.rewards()[i];
            released = false;
          } else if (here[i]) {
            r_laned = lanes.finish_ended(i, laned[i], row, &t_laned);
          } else {
            r_laned = laned[i].step(kActionStand, row, &t_laned);
          }
          ASSERT_EQ(r_laned, r_alone) << "scene " << i << " step " << step;
          ASSERT_EQ(t_laned, t_alone) << "scene " << i << " step " << step;
          ASSERT_EQ(std::memcmp(row, &obs_alone[i * kCatchObservationSize], sizeof(float) * kCatchObservationSize), 0)
              << "scene " << i << " step " << step << " source " << source;
          if (released) {
            ASSERT_EQ(laned[i].last_info().catching_possibility, alone[i].last_info().catching_possibility);
            ASSERT_EQ(laned[i].last_info().outcome, alone[i].last_info().outcome);
          }
          if (t_alone) {
            alone[i].reset(&obs_alone[i * kCatchObservationSize]);
            if (!released) lanes.release(i, laned[i]);
            laned[i].reset(row);
            released = true;
          }
          if (released) in_lanes[i] = lanes.adopt(i, laned[i]);
          // Handing the state back at any time gives the scene stepped alone and its last step's info.
          if (in_lanes[i] && step % 7 == 3) {
            lanes.release(i, laned[i]);
            ASSERT_TRUE(same_scene_state(laned[i].scene(), alone[i].scene())) << "scene " << i << " step " << step;
            ASSERT_EQ(laned[i].last_info().catching_possibility, alone[i].last_info().catching_possibility);
            ASSERT_EQ(laned[i].last_info().blocked, alone[i].last_info().blocked);
          }
        }
      }
      EXPECT_GT(lane_steps, 10 * n) << "source " << source;
    }
  }
}

TEST_P(CatchLanesTest, WarmUpFramesInTheLanesAreTheResetsOwn) {
  // Long warm-ups of fast, close shots: many balls reach the keeper or the goal before the first
  // decision, so that scenes leave the lanes in the middle of their warm-up and step on alone.
  const splkeeper::sim::LaneIsa isa = GetParam();
  CatchConfig config;
  config.frames_before_first_decision = 20;
  config.ball_distance_min_mm = 400.0;
  config.ball_distance_max_mm = 1200.0;
  config.shot_speed_min_mm_s = 1500.0;
  config.shot_speed_max_mm_s = 3000.0;
  const int n = 43;
  std::vector<CatchTask> alone = seeded_tasks<CatchTask>(n, 5, SceneConfig{}, config);
  std::vector<CatchTask> laned = seeded_tasks<CatchTask>(n, 5, SceneConfig{}, config);
  CatchLanes lanes;
  lanes.resize(n, laned[0]);
  std::vector<CatchTask*> starting;
  for (auto& task : laned) starting.push_back(&task);
  int touched = 0, untouched = 0;
  for (int round = 0; round < 3; ++round) {
    std::vector<float> obs_alone(n * kCatchObservationSize), obs_laned(n * kCatchObservationSize);
    for (int i = 0; i < n; ++i) {
      alone[i].reset(&obs_alone[i * kCatchObservationSize]);
      laned[i].start_episode();
    }
    lanes.warm_up(starting.data(), n, isa);
    for (int i = 0; i < n; ++i) {
      laned[i].finish_reset(&obs_laned[i * kCatchObservationSize]);
      ASSERT_TRUE(same_scene_state(laned[i].scene(), alone[i].scene())) << "scene " << i << " round " << round;
      ASSERT_EQ(std::memcmp(&obs_laned[i * kCatchObservationSize], &obs_alone[i * kCatchObservationSize],
                            sizeof(float) * kCatchObservationSize),
                0);
      ASSERT_EQ(laned[i].shot_on_target(), alone[i].shot_on_target());
      ASSERT_EQ(laned[i].shot_crossing_y_mm(), alone[i].shot_crossing_y_mm());
      (alone[i].scene().ball_touched_keeper() ? touched : untouched) += 1;
    }
  }
  EXPECT_GT(touched, 5) << "no warm-up left the lanes";
  EXPECT_GT(untouched, 30);
}

TEST_P(CatchLanesTest, AScenePastItsBlockOrWithAMovingKeeperStaysOutOfTheLanes) {
  (void)GetParam();
  CatchTask task(SceneConfig{}, CatchConfig{});
  task.seed(1, 0);
  float obs[kCatchObservationSize];
  task.reset(obs);
  CatchLanes lanes;
  lanes.resize(1, task);
  EXPECT_TRUE(lanes.adopt(0, task));
  bool terminated = false;
  task.step(kActionBlock, obs, &terminated);
  EXPECT_FALSE(lanes.adopt(0, task));  // blocked
  task.reset(obs);
  task.scene().keeper().command({100.0, 0.0, 0.0});
  EXPECT_FALSE(lanes.adopt(0, task));  // a command to walk
  CatchConfig slow;
  slow.decision_period_s = 0.1;  // three frames a decision
  CatchTask three_frames(SceneConfig{}, slow);
  three_frames.seed(1, 0);
  three_frames.reset(obs);
  EXPECT_FALSE(lanes.adopt(0, three_frames));
}

INSTANTIATE_TEST_SUITE_P(InstructionSets, CatchLanesTest, ::testing::ValuesIn(splkeeper_tests::lane_isas()),
                         splkeeper_tests::lane_isa_test_name);

}  // namespace
