// Plane geometry for the goal scene: vectors, poses and frame changes.
//
// Frames follow B-Human: the field frame has its origin at the field centre and x towards the
// opponent goal; a robot frame has x forward, y left; angles are counter-clockwise in rad.
#pragma once

#include <algorithm>
#include <cmath>

#include "splkeeper/sim/lanes.hpp"

namespace splkeeper::sim {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegPerRad = 180.0 / kPi;
inline constexpr double kRadPerDeg = kPi / 180.0;

// atan2 by range reduction and a short odd series (|error| < 3e-9 rad), written out in plain
// arithmetic: several times faster than libm's, and the same bits on every platform. Selects
// instead of branches, so that it runs in SIMD lanes (and the octant of a random direction is
// a coin flip for a branch predictor).
SPLKEEPER_LANE_INLINE double fast_atan2(double y, double x) {
  constexpr double kTan15Deg = 0.26794919243112270;   // tan(pi/12)
  constexpr double kInvSqrt3 = 0.57735026918962576;
  const double ax = std::abs(x), ay = std::abs(y);
  const double hi = ax > ay ? ax : ay, lo = ax > ay ? ay : ax;
  // t = lo / hi in [0, 1]; above tan 15 deg, atan(t) = pi/6 + atan((t - 1/sqrt3) / (1 + t/sqrt3)),
  // whose argument is within +-tan 15 deg. Both forms as one division.
  const bool reduce = lo > kTan15Deg * hi;
  const double t = reduce ? (lo - kInvSqrt3 * hi) / (hi + kInvSqrt3 * lo) : lo / (hi == 0.0 ? 1.0 : hi);
  const double offset = reduce ? kPi / 6.0 : 0.0;
  const double t2 = t * t;
  // t - t^3/3 + t^5/5 - ... - t^13/13, in Horner form.
  double series = 1.0 / 11.0 - t2 * (1.0 / 13.0);
  series = 1.0 / 9.0 - t2 * series;
  series = 1.0 / 7.0 - t2 * series;
  series = 1.0 / 5.0 - t2 * series;
  series = 1.0 / 3.0 - t2 * series;
  double a = offset + t * (1.0 - t2 * series);
  a = ay > ax ? 0.5 * kPi - a : a;
  // x < 0, or x = -0 (which matters only for y = 0: libm's atan2(+-0, -0) = +-pi). A compare
  // of doubles rather than logic on bools keeps SIMD lanes vectorisable.
  a = std::copysign(1.0, x) < 0.0 ? kPi - a : a;
  return std::copysign(a, y);
}

// A 2-D vector (mm, or mm/s for velocities).
struct Vec2 {
  double x = 0.0;
  double y = 0.0;

  Vec2 operator+(Vec2 o) const { return {x + o.x, y + o.y}; }
  Vec2 operator-(Vec2 o) const { return {x - o.x, y - o.y}; }
  Vec2 operator*(double s) const { return {x * s, y * s}; }
  Vec2& operator+=(Vec2 o) { x += o.x; y += o.y; return *this; }
  Vec2& operator-=(Vec2 o) { x -= o.x; y -= o.y; return *this; }
  double dot(Vec2 o) const { return x * o.x + y * o.y; }
  double norm() const { return std::sqrt(x * x + y * y); }
  double squared_norm() const { return x * x + y * y; }
  SPLKEEPER_LANE_INLINE double angle() const { return fast_atan2(y, x); }
  // Rotated counter-clockwise by an angle given as its cosine and sine.
  Vec2 rotated(double c, double s) const { return {c * x - s * y, s * x + c * y}; }
};

// Wraps an angle to (-pi, pi]. Branches instead of std::remainder, which is slow, since
// the angles met here are sums and differences of a few wrapped angles.
inline double normalize_angle(double a) {
  if (a > kPi || a <= -kPi) {
    a = std::fmod(a, 2.0 * kPi);
    if (a > kPi) a -= 2.0 * kPi;
    else if (a <= -kPi) a += 2.0 * kPi;
  }
  return a;
}

// normalize_angle for an angle within (-3 pi, 3 pi), such as the difference of two wrapped
// angles, without branches: one wrap, which is what normalize_angle computes there.
SPLKEEPER_LANE_INLINE double wrap_angle_once(double a) {
  return a > kPi ? a - 2.0 * kPi : (a <= -kPi ? a + 2.0 * kPi : a);
}

// A robot pose in the field frame: position (mm) and heading (rad).
struct Pose2 {
  Vec2 position;
  double theta = 0.0;

  // A field-frame point expressed in this pose's frame.
  Vec2 to_local(Vec2 p) const {
    return (p - position).rotated(std::cos(theta), -std::sin(theta));
  }
  // A field-frame direction (e.g. a velocity) expressed in this pose's frame.
  Vec2 direction_to_local(Vec2 d) const { return d.rotated(std::cos(theta), -std::sin(theta)); }
  // A point of this pose's frame expressed in the field frame.
  Vec2 to_field(Vec2 p) const { return p.rotated(std::cos(theta), std::sin(theta)) + position; }
};

// A robot frame with its heading's cosine and sine cached, for many frame changes per step.
struct RobotFrame {
  Vec2 origin;
  double cos_theta = 1.0;
  double sin_theta = 0.0;

  static RobotFrame of(const Pose2& pose) { return {pose.position, std::cos(pose.theta), std::sin(pose.theta)}; }
  Vec2 to_local(Vec2 p) const { return (p - origin).rotated(cos_theta, -sin_theta); }
  Vec2 direction_to_local(Vec2 d) const { return d.rotated(cos_theta, -sin_theta); }
  Vec2 to_field(Vec2 p) const { return p.rotated(cos_theta, sin_theta) + origin; }
  Vec2 direction_to_field(Vec2 d) const { return d.rotated(cos_theta, sin_theta); }
};

// Where the segment from (px, py) to (px + dx, py + dy) first enters the box |x| <= hx,
// |y| <= hy (Liang-Barsky clipping against the two slabs): the segment parameter in [0, 1], or -1
// when the segment misses the box. Without branches, for SIMD lanes.
SPLKEEPER_LANE_INLINE double segment_box_entry(double px, double py, double dx, double dy, double hx, double hy) {
  // A segment parallel to a slab is inside it throughout or never.
  const bool x_flat = dx == 0.0, y_flat = dy == 0.0;
  const double ax = (-hx - px) / (x_flat ? 1.0 : dx), bx = (hx - px) / (x_flat ? 1.0 : dx);
  const double ay = (-hy - py) / (y_flat ? 1.0 : dy), by = (hy - py) / (y_flat ? 1.0 : dy);
  double enter = 0.0, leave = 1.0;
  enter = x_flat ? enter : std::max(enter, ax > bx ? bx : ax);
  leave = x_flat ? leave : std::min(leave, ax > bx ? ax : bx);
  enter = y_flat ? enter : std::max(enter, ay > by ? by : ay);
  leave = y_flat ? leave : std::min(leave, ay > by ? ay : by);
  const double miss = (x_flat ? (std::abs(px) > hx ? 1.0 : 0.0) : 0.0) +
                      (y_flat ? (std::abs(py) > hy ? 1.0 : 0.0) : 0.0) + (enter > leave ? 1.0 : 0.0);
  return miss != 0.0 ? -1.0 : enter;
}

// Closest point to p on the segment from a to b.
inline Vec2 closest_point_on_segment(Vec2 p, Vec2 a, Vec2 b) {
  const Vec2 ab = b - a;
  const double len2 = ab.squared_norm();
  double t = len2 > 0.0 ? (p - a).dot(ab) / len2 : 0.0;
  t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
  return a + ab * t;
}

}  // namespace splkeeper::sim
