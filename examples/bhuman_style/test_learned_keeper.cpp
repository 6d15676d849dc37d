// The B-Human-style keeper module against a fake frame loop: the simulator plays the world at
// 30 Hz, its ball model and the keeper's pose are handed over as B-Human's representations
// (relative ball, float fields), and the module's walk commands drive the simulated keeper.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "learned_keeper.hpp"
#include "splkeeper/deploy/policy_writer.hpp"
#include "splkeeper/tasks/position.hpp"

namespace {

namespace deploy = splkeeper::deploy;
namespace learn = splkeeper::learn;
namespace sim = splkeeper::sim;
namespace tasks = splkeeper::tasks;
using bhuman_style::BallModel;
using bhuman_style::FrameInfo;
using bhuman_style::LearnedKeeper;
using bhuman_style::MotionRequest;
using bhuman_style::RobotPose;

learn::ObservationEncoder encoder(const float* low, const float* high, int dims, int tiles) {
  learn::TileCoderConfig c;
  c.low.assign(low, low + dims);
  c.high.assign(high, high + dims);
  c.tiles_per_dim.assign(static_cast<std::size_t>(dims), tiles);
  c.num_tilings = 8;
  return learn::ObservationEncoder(learn::TileCoder(c), learn::ObservationTransform(dims));
}

// A policy whose every feature prefers `preferred[i]` on learner i (weight 1, others 0).
deploy::Policy policy_preferring(const deploy::PolicyData& fields, const learn::ObservationEncoder& e,
                                 const std::vector<int>& actions, const std::vector<int>& preferred) {
  std::vector<double> w;
  for (std::size_t i = 0; i < actions.size(); ++i)
    for (std::uint32_t f = 0; f < e.coder().num_features(); ++f)
      for (int a = 0; a < actions[i]; ++a) w.push_back(a == preferred[i] ? 1.0 : 0.0);
  const deploy::OwnedPolicy owned = deploy::owned_policy(fields, e, actions, w);
  const std::vector<unsigned char> bytes = deploy::policy_file_bytes(owned.data);
  deploy::Policy p;
  EXPECT_EQ(p.load(bytes.data(), bytes.size()), deploy::Status::kOk) << p.error_message();
  return p;
}

// The world's ball model and keeper pose as B-Human's representations hold them.
void representations_of(const sim::Scene& scene, std::uint32_t time_ms, BallModel& ball, RobotPose& pose) {
  const sim::RobotFrame frame = scene.keeper().frame();
  const sim::BallModelState& m = scene.perception().state().model;
  const sim::Vec2 position = frame.to_local({m.x, m.y}), velocity = frame.direction_to_local({m.vx, m.vy});
  const sim::Vec2 percept = frame.to_local(scene.perception().state().memory.last_percept);
  ball.estimate.position = {static_cast<float>(position.x), static_cast<float>(position.y)};
  ball.estimate.velocity = {static_cast<float>(velocity.x), static_cast<float>(velocity.y)};
  ball.lastPerception = {static_cast<float>(percept.x), static_cast<float>(percept.y)};
  ball.timeWhenLastSeen = time_ms;
  pose.translation = {static_cast<float>(scene.keeper().pose().position.x),
                      static_cast<float>(scene.keeper().pose().position.y)};
  pose.rotation = static_cast<float>(scene.keeper().pose().theta);
}

struct World {
  tasks::PositionTask task;
  deploy::Policy catching;
  deploy::Policy positioning;

  World(int block, std::vector<int> levels) : task(sim::SceneConfig{}, tasks::PositionConfig{}, false) {
    const tasks::CatchTask catch_task(sim::SceneConfig{}, tasks::CatchConfig{});
    catching = policy_preferring(deploy::catch_policy_fields(catch_task),
                                 encoder(tasks::kCatchObservationLow, tasks::kCatchObservationHigh, 4, 4), {2}, {block});
    const int n = task.config().velocity_levels;
    positioning = policy_preferring(deploy::position_policy_fields(task),
                                    encoder(tasks::kPositionObservationLow, tasks::kPositionObservationHigh, 5, 2),
                                    {n, n, n}, levels);
  }
};

// Runs `frames` camera frames of the world with the module in the loop; returns the requests.
std::vector<MotionRequest> frame_loop(World& world, LearnedKeeper& module, int frames, std::vector<float>* worst_error) {
  std::vector<MotionRequest> requests;
  sim::Scene& scene = world.task.scene();
  const double frame_s = scene.perception().frame_period_s();
  for (int k = 0; k < frames; ++k) {
    BallModel ball;
    RobotPose pose;
    const auto time_ms = static_cast<std::uint32_t>(std::lround(k * frame_s * 1000.0));
    representations_of(scene, time_ms, ball, pose);
    const MotionRequest r = module.update({time_ms}, ball, pose);
    requests.push_back(r);
    if (worst_error != nullptr && module.decided_position()) {
      float expected[tasks::kPositionObservationSize];
      world.task.observe(expected);
      for (int i = 0; i < tasks::kPositionObservationSize; ++i)
        (*worst_error)[i] = std::max((*worst_error)[i], std::abs(module.position_observation()[i] - expected[i]));
    }
    if (r.motion == MotionRequest::walk)
      scene.keeper().command({r.walkSpeed.translation.x, r.walkSpeed.translation.y, r.walkSpeed.rotation});
    scene.step_frames(1);
  }
  return requests;
}

TEST(BHumanStyleKeeper, WalksWithThePositioningPolicysCommandsAndObservesAsTheTask) {
  World world(tasks::kActionStand, {4, 0, 2});
  LearnedKeeper module(world.catching, world.positioning);
  float obs[tasks::kPositionObservationSize];
  world.task.seed(1, 0);
  world.task.reset(obs);
  const sim::Pose2 start = world.task.scene().keeper().pose();
  std::vector<float> worst(tasks::kPositionObservationSize, 0.f);
  const std::vector<MotionRequest> requests = frame_loop(world, module, 90, &worst);
  const tasks::PositionConfig& c = world.task.config();
  for (const MotionRequest& r : requests) {
    ASSERT_EQ(r.motion, MotionRequest::walk);
    EXPECT_FLOAT_EQ(r.walkSpeed.translation.x, static_cast<float>(c.vx_max_mm_s));
    EXPECT_FLOAT_EQ(r.walkSpeed.translation.y, static_cast<float>(c.vy_min_mm_s));
    EXPECT_FLOAT_EQ(r.walkSpeed.rotation, 0.f);
  }
  // The relative ball and float pose cost at most rounding: 0.01 deg, 0.1 mm.
  for (int i = 0; i < tasks::kPositionObservationSize; ++i) EXPECT_LT(worst[i], i < 3 ? 0.01f : 0.1f) << i;
  // Three seconds of walking forward at vx_max moved the keeper forward in its own frame.
  const sim::Vec2 moved = start.to_local(world.task.scene().keeper().pose().position);
  EXPECT_GT(moved.x, 0.5 * c.vx_max_mm_s);
}

// The keeper on its goal line facing the field, the ball 1.5 m in front, kicked at the goal or
// lying still.
void place_shot(World& world, double speed_mm_s) {
  float obs[tasks::kPositionObservationSize];
  world.task.seed(2, 0);
  world.task.reset(obs);
  sim::Scene& scene = world.task.scene();
  const double goal_x = scene.field().goal_line_x();
  scene.place({{goal_x + 1700.0, 150.0}, {0.0, 0.0}}, {{goal_x + 200.0, 0.0}, 0.0});
  const sim::Vec2 to_goal = sim::Vec2{goal_x, 0.0} - sim::Vec2{goal_x + 1700.0, 150.0};
  if (speed_mm_s > 0.0) scene.kick(to_goal * (speed_mm_s / to_goal.norm()));
}

TEST(BHumanStyleKeeper, BlocksABallRollingAtItWhenTheCatchingPolicySaysBlockAndHoldsTheBlock) {
  World world(tasks::kActionBlock, {2, 2, 2});
  LearnedKeeper module(world.catching, world.positioning);
  place_shot(world, 1500.0);
  const std::vector<MotionRequest> requests = frame_loop(world, module, 60, nullptr);
  std::size_t first_block = requests.size();
  for (std::size_t k = 0; k < requests.size(); ++k)
    if (requests[k].keyframeMotionRequest == MotionRequest::genuflect) {
      first_block = k;
      break;
    }
  ASSERT_LT(first_block, 10u);  // once the ball model reports the rolling ball's velocity
  for (std::size_t k = first_block; k < requests.size(); ++k) EXPECT_EQ(requests[k].motion, MotionRequest::keyframeMotion);
  EXPECT_GT(module.catch_observation()[0], 0.f);  // the ball in front of the keeper
}

TEST(BHumanStyleKeeper, DoesNotBlockABallAtRest) {
  World world(tasks::kActionBlock, {2, 2, 2});
  LearnedKeeper module(world.catching, world.positioning);
  place_shot(world, 0.0);
  for (const MotionRequest& r : frame_loop(world, module, 60, nullptr)) EXPECT_EQ(r.motion, MotionRequest::walk);
}

}  // namespace
