// SPL field geometry: the goal, its posts and the "wholly over the line" rules that decide
// goals and outs.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

#include <algorithm>

#include "splkeeper/sim/field.hpp"
#include "splkeeper/sim/scene.hpp"

namespace {

using splkeeper::sim::check_field;
using splkeeper::sim::Field;
using splkeeper::sim::FieldParams;

TEST(FieldTest, SplDimensions) {
  const Field field{};
  EXPECT_DOUBLE_EQ(field.goal_line_x(), -4500.0);
  EXPECT_DOUBLE_EQ(field.goal_radius(), 750.0);  // the paper's goalRadius
  EXPECT_DOUBLE_EQ(field.post_y(), 800.0);       // post centres 1600 apart
  EXPECT_DOUBLE_EQ(field.goal_center().x, -4500.0);
  EXPECT_DOUBLE_EQ(field.goal_center().y, 0.0);
  EXPECT_DOUBLE_EQ(field.goal_area_center().x, -4200.0);
}

TEST(FieldTest, GoalOnlyWhenTheBallIsWhollyOverTheLine) {
  const Field field{};
  const double r = 50.0;
  // The line is 50 mm wide, centred on x = -4500: its outer edge is at -4525.
  EXPECT_FALSE(field.ball_in_goal({-4500.0, 0.0}, r));  // on the line
  EXPECT_FALSE(field.ball_in_goal({-4574.0, 0.0}, r));  // still touching the line
  EXPECT_TRUE(field.ball_in_goal({-4576.0, 0.0}, r));
  EXPECT_TRUE(field.ball_in_goal({-4900.0, 700.0}, r));
  EXPECT_TRUE(field.ball_in_goal({-4900.0, -700.0}, r));
  // Wide of the mouth or behind the back net is not a goal.
  EXPECT_FALSE(field.ball_in_goal({-4700.0, 900.0}, r));
  EXPECT_FALSE(field.ball_in_goal({-5100.0, 0.0}, r));
  // In front of the goal.
  EXPECT_FALSE(field.ball_in_goal({-4000.0, 0.0}, r));
}

TEST(FieldTest, OutOnlyWhenWhollyOutsideTheLinesAndNotInTheGoal) {
  const Field field{};
  const double r = 50.0;
  EXPECT_FALSE(field.ball_out({0.0, 0.0}, r));
  EXPECT_FALSE(field.ball_out({-4560.0, 1200.0}, r));  // touching the goal line
  EXPECT_TRUE(field.ball_out({-4580.0, 1200.0}, r));   // over the goal line, wide
  EXPECT_FALSE(field.ball_out({-4700.0, 0.0}, r));     // a goal, not an out
  EXPECT_FALSE(field.ball_out({0.0, 3070.0}, r));      // touching the side line
  EXPECT_TRUE(field.ball_out({0.0, 3080.0}, r));
  EXPECT_TRUE(field.ball_out({0.0, -3080.0}, r));
  EXPECT_TRUE(field.ball_out({4580.0, 0.0}, r));  // over the far goal line
  // Goal and out exclude each other everywhere.
  for (double x = -5200.0; x <= -4400.0; x += 10.0)
    for (double y = -1500.0; y <= 1500.0; y += 10.0)
      ASSERT_FALSE(field.ball_in_goal({x, y}, r) && field.ball_out({x, y}, r)) << x << ", " << y;
}

TEST(FieldTest, CheckFieldRefusesContradictions) {
  FieldParams ok;
  EXPECT_NO_THROW(check_field(ok));
  FieldParams narrow_area;
  narrow_area.goal_area_width_mm = 1500.0;  // narrower than the goal
  EXPECT_THROW(check_field(narrow_area), std::invalid_argument);
  FieldParams shallow_penalty;
  shallow_penalty.penalty_area_depth_mm = 500.0;
  EXPECT_THROW(check_field(shallow_penalty), std::invalid_argument);
  FieldParams out_of_range;
  out_of_range.length_mm = 100.0;
  EXPECT_THROW(check_field(out_of_range), std::invalid_argument);
  try {
    check_field(out_of_range);
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("field.length_mm"), std::string::npos) << e.what();
  }
}

}  // namespace

namespace {

// The least x a ball shot straight at the left post's centre line reaches (exact percepts).
double closest_approach_to_post(double setback_mm) {
  splkeeper::sim::SceneConfig config;
  config.perception.percept_noise_scale = 0.0;
  config.field.goal_post_setback_mm = setback_mm;
  splkeeper::sim::Scene scene(config);
  const double post_y = splkeeper::sim::Field{config.field}.post_y();
  scene.place({{-3500.0, post_y}, {-1200.0, 0.0}}, splkeeper::sim::Pose2{{-4300.0, -600.0}, 0.0});
  double least = scene.ball().position.x;
  for (int i = 0; i < 90; ++i) {
    scene.step_frames(1, false);
    least = std::min(least, scene.ball().position.x);
  }
  return least;
}

TEST(FieldTest, PostsStandTheirSetbackBehindTheGoalLine) {
  // B-Human's field file: post centres 25 mm behind the goal line's centre (the nao preset).
  const double r = 50.0 + 50.0;  // post radius plus ball radius
  const double on_line = closest_approach_to_post(0.0), set_back = closest_approach_to_post(25.0);
  // Sampled at frame ends, after the bounce: within a frame's travel of the contact.
  EXPECT_NEAR(on_line, -4500.0 + r, 10.0);
  EXPECT_NEAR(set_back, -4525.0 + r, 10.0);
  EXPECT_NEAR(set_back - on_line, -25.0, 5.0);
}

}  // namespace
