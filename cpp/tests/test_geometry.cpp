// Plane geometry: frame changes are inverse to each other, rotate counter-clockwise, and the
// cached-trigonometry frame agrees with the pose it was built from.
#include <gtest/gtest.h>

#include <cmath>

#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/rng.hpp"

namespace {

using splkeeper::sim::closest_point_on_segment;
using splkeeper::sim::kPi;
using splkeeper::sim::kRadPerDeg;
using splkeeper::sim::normalize_angle;
using splkeeper::sim::Pose2;
using splkeeper::sim::Rng;
using splkeeper::sim::RobotFrame;
using splkeeper::sim::Vec2;

TEST(GeometryTest, VectorArithmeticNormAndAngle) {
  const Vec2 a{3.0, 4.0}, b{-1.0, 2.0};
  EXPECT_DOUBLE_EQ(a.norm(), 5.0);
  EXPECT_DOUBLE_EQ(a.squared_norm(), 25.0);
  EXPECT_DOUBLE_EQ(a.dot(b), 5.0);
  EXPECT_DOUBLE_EQ((a + b).x, 2.0);
  EXPECT_DOUBLE_EQ((a - b).y, 2.0);
  EXPECT_DOUBLE_EQ((a * 2.0).y, 8.0);
  EXPECT_DOUBLE_EQ((Vec2{0.0, 1.0}).angle(), 0.5 * kPi);
  EXPECT_DOUBLE_EQ((Vec2{-1.0, 0.0}).angle(), kPi);
}

TEST(GeometryTest, VectorAngleMatchesAtan2InEveryQuadrant) {
  // Vec2::angle uses the project's own atan2, documented to within 3e-9 rad of libm's.
  Rng rng(5, 0);
  for (int i = 0; i < 200000; ++i) {
    const Vec2 v{rng.uniform(-3000.0, 3000.0), rng.uniform(-3000.0, 3000.0)};
    ASSERT_NEAR(v.angle(), std::atan2(v.y, v.x), 3e-9) << v.x << ", " << v.y;
  }
  // Axes, diagonals and tiny or huge vectors.
  for (double scale : {1e-9, 1.0, 1e9}) {
    for (int k = -8; k <= 8; ++k) {
      const double a = k * kPi / 8.0;
      const Vec2 v{scale * std::cos(a), scale * std::sin(a)};
      ASSERT_NEAR(v.angle(), std::atan2(v.y, v.x), 3e-9) << "k " << k << " scale " << scale;
    }
  }
  EXPECT_EQ((Vec2{0.0, 0.0}).angle(), 0.0);
  EXPECT_NEAR((Vec2{-1.0, -1e-12}).angle(), -kPi, 1e-8);
  EXPECT_NEAR((Vec2{-1.0, 1e-12}).angle(), kPi, 1e-8);
}

TEST(GeometryTest, RotationIsCounterClockwise) {
  const double q = 0.5 * kPi;
  const Vec2 r = Vec2{1.0, 0.0}.rotated(std::cos(q), std::sin(q));
  EXPECT_NEAR(r.x, 0.0, 1e-15);
  EXPECT_NEAR(r.y, 1.0, 1e-15);
}

TEST(GeometryTest, NormalizeAngleWrapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(normalize_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(normalize_angle(-kPi), kPi);
  EXPECT_NEAR(normalize_angle(3.0 * kPi), kPi, 1e-12);
  EXPECT_NEAR(normalize_angle(2.0 * kPi + 0.3), 0.3, 1e-12);
  EXPECT_NEAR(normalize_angle(-2.0 * kPi - 0.3), -0.3, 1e-12);
  EXPECT_DOUBLE_EQ(normalize_angle(0.7), 0.7);
  Rng rng(1, 0);
  for (int i = 0; i < 10000; ++i) {
    const double a = rng.uniform(-50.0, 50.0);
    const double w = normalize_angle(a);
    ASSERT_GT(w, -kPi);
    ASSERT_LE(w, kPi);
    // Same direction.
    ASSERT_NEAR(std::cos(w), std::cos(a), 1e-9);
    ASSERT_NEAR(std::sin(w), std::sin(a), 1e-9);
  }
}

TEST(GeometryTest, PoseFrameChangesAreInverse) {
  Rng rng(2, 0);
  for (int i = 0; i < 1000; ++i) {
    const Pose2 pose{{rng.uniform(-4500, 4500), rng.uniform(-3000, 3000)}, rng.uniform(-kPi, kPi)};
    const Vec2 p{rng.uniform(-5000, 5000), rng.uniform(-5000, 5000)};
    const Vec2 back = pose.to_field(pose.to_local(p));
    ASSERT_NEAR(back.x, p.x, 1e-9);
    ASSERT_NEAR(back.y, p.y, 1e-9);
    // Distances are kept.
    ASSERT_NEAR(pose.to_local(p).norm(), (p - pose.position).norm(), 1e-9);
  }
}

TEST(GeometryTest, PointAheadOfTheRobotHasPositiveLocalX) {
  // A robot at (-4300, 100) facing +y sees a point 500 mm further along +y straight ahead,
  // and a point at larger x on its right (negative local y).
  const Pose2 pose{{-4300.0, 100.0}, 0.5 * kPi};
  const Vec2 ahead = pose.to_local({-4300.0, 600.0});
  EXPECT_NEAR(ahead.x, 500.0, 1e-9);
  EXPECT_NEAR(ahead.y, 0.0, 1e-9);
  const Vec2 right = pose.to_local({-4000.0, 100.0});
  EXPECT_NEAR(right.x, 0.0, 1e-9);
  EXPECT_NEAR(right.y, -300.0, 1e-9);
  // Directions ignore the translation.
  const Vec2 v = pose.direction_to_local({0.0, -1000.0});
  EXPECT_NEAR(v.x, -1000.0, 1e-9);
  EXPECT_NEAR(v.y, 0.0, 1e-9);
}

TEST(GeometryTest, RobotFrameAgreesWithPose) {
  Rng rng(3, 0);
  for (int i = 0; i < 1000; ++i) {
    const Pose2 pose{{rng.uniform(-4500, 4500), rng.uniform(-3000, 3000)}, rng.uniform(-kPi, kPi)};
    const RobotFrame frame = RobotFrame::of(pose);
    const Vec2 p{rng.uniform(-5000, 5000), rng.uniform(-5000, 5000)};
    const Vec2 a = frame.to_local(p), b = pose.to_local(p);
    ASSERT_NEAR(a.x, b.x, 1e-9);
    ASSERT_NEAR(a.y, b.y, 1e-9);
    const Vec2 da = frame.direction_to_local(p), db = pose.direction_to_local(p);
    ASSERT_NEAR(da.x, db.x, 1e-9);
    ASSERT_NEAR(da.y, db.y, 1e-9);
    const Vec2 f = frame.to_field(a);
    ASSERT_NEAR(f.x, p.x, 1e-9);
    ASSERT_NEAR(f.y, p.y, 1e-9);
    const Vec2 d = frame.direction_to_field(da);
    ASSERT_NEAR(d.x, p.x, 1e-9);
    ASSERT_NEAR(d.y, p.y, 1e-9);
  }
}

TEST(GeometryTest, ClosestPointOnSegment) {
  const Vec2 a{0.0, 0.0}, b{10.0, 0.0};
  const Vec2 mid = closest_point_on_segment({4.0, 3.0}, a, b);
  EXPECT_DOUBLE_EQ(mid.x, 4.0);
  EXPECT_DOUBLE_EQ(mid.y, 0.0);
  const Vec2 before = closest_point_on_segment({-5.0, 3.0}, a, b);
  EXPECT_DOUBLE_EQ(before.x, 0.0);
  const Vec2 after = closest_point_on_segment({15.0, -3.0}, a, b);
  EXPECT_DOUBLE_EQ(after.x, 10.0);
  const Vec2 degenerate = closest_point_on_segment({3.0, 3.0}, a, a);
  EXPECT_DOUBLE_EQ(degenerate.x, 0.0);
  EXPECT_DOUBLE_EQ(degenerate.y, 0.0);
  // The closest point is no farther than either end and than any sampled point of the segment.
  Rng rng(4, 0);
  for (int i = 0; i < 200; ++i) {
    const Vec2 p{rng.uniform(-20, 20), rng.uniform(-20, 20)};
    const Vec2 s{rng.uniform(-20, 20), rng.uniform(-20, 20)}, e{rng.uniform(-20, 20), rng.uniform(-20, 20)};
    const double best = (closest_point_on_segment(p, s, e) - p).norm();
    for (int k = 0; k <= 100; ++k) {
      const Vec2 q = s + (e - s) * (k / 100.0);
      ASSERT_LE(best, (q - p).norm() + 1e-9);
    }
  }
}

TEST(GeometryTest, DegreeRadianConstants) {
  EXPECT_NEAR(90.0 * kRadPerDeg, 0.5 * kPi, 1e-15);
  EXPECT_NEAR(splkeeper::sim::kDegPerRad * kRadPerDeg, 1.0, 1e-15);
}

}  // namespace
