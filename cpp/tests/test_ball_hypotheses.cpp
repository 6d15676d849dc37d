// B-Human's multi-hypothesis ball model (ball_model.hypotheses, nao preset): a kick from rest
// is tracked within a few frames, a ball at rest is reported at rest, a steadily rolling ball is
// tracked as well as by the single filter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "filter_testing.hpp"
#include "splkeeper/sim/ball.hpp"
#include "splkeeper/sim/perception.hpp"

namespace {

using splkeeper::sim::BallPhysics;
using splkeeper::sim::BallState;
using splkeeper::sim::Perception;
using splkeeper::sim::PerceptionParams;
using splkeeper::sim::Pose2;
using splkeeper::sim::Rng;
using splkeeper::sim::RobotFrame;
using splkeeper::sim::Vec2;

using splkeeper_tests::nao_filter;

const Pose2 kKeeper{{-4300.0, 0.0}, 0.0};
constexpr double kDeceleration = 300.0;

// Seconds from a kick to the first frame whose reported speed is at least `fraction` of the
// true speed and whose direction is within 25 deg (10 s if never). The ball lies 1300 mm in
// front of the keeper for `rest_s`, then rolls at `speed` towards a point `aim_y` to the side.
double kick_delay(const PerceptionParams& p, unsigned seed, double speed, double aim_y, double rest_s,
                  double fraction) {
  Perception perception(p, kDeceleration);
  const BallPhysics physics(kDeceleration);
  Rng rng(seed, 7);
  BallState ball{{kKeeper.position.x + 1300.0, 0.0}, {0.0, 0.0}};
  perception.start(ball, RobotFrame::of(kKeeper), false, rng);
  const double dt = perception.frame_period_s();
  const int rest_frames = static_cast<int>(std::lround(rest_s / dt));
  for (int i = 0; i < rest_frames; ++i) perception.frame(ball, RobotFrame::of(kKeeper), false, rng);
  const Vec2 to{kKeeper.position.x - ball.position.x, aim_y - ball.position.y};
  const double n = std::hypot(to.x, to.y);
  ball.velocity = {speed * to.x / n, speed * to.y / n};
  for (int i = 1; i <= 60; ++i) {
    physics.advance(ball, dt);
    perception.frame(ball, RobotFrame::of(kKeeper), false, rng);
    const Vec2 v = perception.estimate().velocity, t = ball.velocity;
    const double sv = std::hypot(v.x, v.y), st = std::hypot(t.x, t.y);
    const bool aligned = v.x * t.x + v.y * t.y >= std::cos(25.0 * M_PI / 180.0) * sv * st;
    if (sv >= fraction * st && aligned && st > 0.0) return i * dt;
  }
  return 10.0;
}

struct Quantiles {
  double median, p90;
};

Quantiles delays(const PerceptionParams& p, double fraction, int kicks) {
  std::vector<double> d;
  const double aims[3] = {0.0, 500.0, -500.0};
  for (int s = 0; s < kicks; ++s) {
    const double speed = 1000.0 + 600.0 * ((s * 7919) % 101) / 100.0;  // 1000-1600 mm/s
    d.push_back(kick_delay(p, 100 + s, speed, aims[s % 3], 1.0 + 0.01 * (s % 17), fraction));
  }
  std::sort(d.begin(), d.end());
  return {d[d.size() / 2], d[d.size() * 9 / 10]};
}

// Fraction of frames after the first 4 percepts at which a ball lying 1300 mm (or `distance`)
// away is reported faster than 80 mm/s, over `episodes` episodes of `seconds`.
double false_moving_rate(const PerceptionParams& p, int episodes, double seconds, double* fastest) {
  long moving = 0, frames = 0;
  *fastest = 0.0;
  for (int e = 0; e < episodes; ++e) {
    Perception perception(p, kDeceleration);
    Rng rng(500 + e, 7);
    const BallState ball{{kKeeper.position.x + 1000.0 + 20.0 * (e % 100), 300.0 * ((e % 5) - 2)}, {0.0, 0.0}};
    perception.start(ball, RobotFrame::of(kKeeper), false, rng);
    const int n = static_cast<int>(seconds / perception.frame_period_s());
    for (int i = 2; i <= n; ++i) {
      perception.frame(ball, RobotFrame::of(kKeeper), false, rng);
      if (i < 4) continue;
      const Vec2 v = perception.estimate().velocity;
      const double s = std::hypot(v.x, v.y);
      *fastest = std::max(*fastest, s);
      moving += s > 80.0;
      ++frames;
    }
  }
  return static_cast<double>(moving) / static_cast<double>(frames);
}

// RMS position error of the reported estimate over a ball rolling from 3 m out at 1200 mm/s
// (from its 10th frame on, so that both filters have started), over `episodes`.
double rolling_rms(const PerceptionParams& p, int episodes) {
  double sum = 0.0;
  long n = 0;
  for (int e = 0; e < episodes; ++e) {
    Perception perception(p, kDeceleration);
    const BallPhysics physics(kDeceleration);
    Rng rng(900 + e, 7);
    BallState ball{{kKeeper.position.x + 3000.0, 200.0 * ((e % 5) - 2)}, {-1200.0, 60.0 * ((e % 3) - 1)}};
    perception.start(ball, RobotFrame::of(kKeeper), false, rng);
    for (int i = 2; i <= 60; ++i) {
      physics.advance(ball, perception.frame_period_s());
      perception.frame(ball, RobotFrame::of(kKeeper), false, rng);
      if (i < 10) continue;
      const Vec2 d = perception.estimate().position - ball.position;
      sum += d.x * d.x + d.y * d.y;
      ++n;
    }
  }
  return std::sqrt(sum / static_cast<double>(n));
}

TEST(BallHypothesesTest, AKickFromRestIsTrackedWithinAFewFrames) {
  const Quantiles before = delays(nao_filter(0), 0.75, 300), after = delays(nao_filter(1), 0.75, 300);
  std::printf("kick to |v| >= 75%% |v_true|: single filter median %.3f s p90 %.3f s; hypotheses median %.3f s p90 %.3f s\n",
              before.median, before.p90, after.median, after.p90);
  // The single filter's tiny process noise keeps it below 75 % for over 2 s.
  EXPECT_GE(before.median, 2.0);
  EXPECT_LE(after.median, 0.3);
  EXPECT_LE(after.p90, 0.5);
}

TEST(BallHypothesesTest, ABallAtRestIsReportedAtRest) {
  double fastest_before = 0.0, fastest_after = 0.0;
  const double before = false_moving_rate(nao_filter(0), 50, 10.0, &fastest_before);
  const double after = false_moving_rate(nao_filter(1), 50, 10.0, &fastest_after);
  std::printf("ball at rest reported > 80 mm/s: single filter %.4f of frames (fastest %.0f mm/s); "
              "hypotheses %.4f (fastest %.0f mm/s)\n",
              before, fastest_before, after, fastest_after);
  EXPECT_GT(before, 0.01);
  EXPECT_LE(fastest_after, 80.0);  // never reported moving, over 50 x 10 s
}

TEST(BallHypothesesTest, ARollingBallIsTrackedAsWellAsByTheSingleFilter) {
  const double before = rolling_rms(nao_filter(0), 100), after = rolling_rms(nao_filter(1), 100);
  std::printf("rolling ball RMS position error: single filter %.1f mm, hypotheses %.1f mm\n", before, after);
  EXPECT_LE(after, 1.1 * before);
}

}  // namespace
