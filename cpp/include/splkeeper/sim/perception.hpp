// The keeper's view of the ball: noisy percepts at camera rate, filtered by a ball model.
//
// Percept noise follows B-Human's measurement covariance model: an angular error of the camera
// ray turns into a radial error h / tan(atan(h/d) - e_r) - d (camera height h, distance d) and a
// lateral error tan(e_l) d, with e_l larger while walking. Like the robot, the keeper filters
// percepts with a Kalman filter whose prediction uses the same constant-deceleration rolling
// model as the simulation. The filter runs in the field frame (self-localisation is taken as
// exact), so the keeper's own motion does not disturb it.
#pragma once

#include <cmath>

#include "splkeeper/sim/ball.hpp"
#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/params.hpp"
#include "splkeeper/sim/rng.hpp"

namespace splkeeper::sim {

// Camera and ball-model constants.
struct PerceptionParams {
  double camera_rate_hz = 30.0;  // percepts per second (one camera)
  double camera_height_mm = 500.0;
  double radial_angle_error_rad = 0.02;
  double lateral_angle_error_standing_rad = 0.04;
  double lateral_angle_error_walking_rad = 0.06;
  double max_radial_sigma_mm = 3000.0;  // the radial model diverges near the horizon
  double percept_noise_scale = 1.0;      // 0 gives exact percepts
  // Ball model (Kalman filter): white-noise acceleration of the process and initial velocity
  // uncertainty (the keeper first sees the ball as it is kicked).
  double process_accel_sigma_mm_s2 = 800.0;
  double initial_velocity_sigma_mm_s = 1500.0;
};

template <class V>
void visit_params(PerceptionParams& p, V&& v) {
  v("camera_rate_hz", p.camera_rate_hz, 1.0, 1000.0, "ball percepts per second, Hz");
  v("camera_height_mm", p.camera_height_mm, 50.0, 2000.0, "camera height above ground, mm");
  v("radial_angle_error_rad", p.radial_angle_error_rad, 0.0, 0.5, "camera ray elevation error, rad");
  v("lateral_angle_error_standing_rad", p.lateral_angle_error_standing_rad, 0.0, 0.5,
    "camera ray azimuth error while standing, rad");
  v("lateral_angle_error_walking_rad", p.lateral_angle_error_walking_rad, 0.0, 0.5,
    "camera ray azimuth error while walking, rad");
  v("max_radial_sigma_mm", p.max_radial_sigma_mm, 1.0, 1e5, "cap of the radial percept sigma, mm");
  v("percept_noise_scale", p.percept_noise_scale, 0.0, 10.0, "multiplies both percept sigmas");
  v("process_accel_sigma_mm_s2", p.process_accel_sigma_mm_s2, 0.0, 1e5,
    "ball model process noise (white acceleration), mm/s^2");
  v("initial_velocity_sigma_mm_s", p.initial_velocity_sigma_mm_s, 1.0, 1e5,
    "ball model initial velocity uncertainty, mm/s");
}

// Standard deviations of one percept, mm: along the ray and across it.
struct PerceptSigma {
  double radial_mm;
  double lateral_mm;
};

// B-Human's percept noise model, with the tangents of its angle errors computed once.
class PerceptNoiseModel {
 public:
  explicit PerceptNoiseModel(const PerceptionParams& p)
      : height_(p.camera_height_mm),
        tan_radial_(std::tan(p.radial_angle_error_rad)),
        tan_lateral_standing_(std::tan(p.lateral_angle_error_standing_rad)),
        tan_lateral_walking_(std::tan(p.lateral_angle_error_walking_rad)),
        max_radial_(p.max_radial_sigma_mm),
        scale_(p.percept_noise_scale) {}

  // Sigmas at distance d (mm) from the camera's foot point.
  PerceptSigma sigma(double distance_mm, bool walking) const {
    const double d = std::max(distance_mm, 1.0);
    // h / tan(atan(h/d) - e) - d with the tangent difference formula, multiplied through by d:
    // h (d + h tan e) / (h - d tan e) - d. One division, no atan.
    const double denom = height_ - d * tan_radial_;
    double radial = max_radial_;
    if (denom > 0.0) radial = std::min(height_ * (d + height_ * tan_radial_) / denom - d, max_radial_);
    const double tan_lateral = walking ? tan_lateral_walking_ : tan_lateral_standing_;
    return {radial * scale_, tan_lateral * d * scale_};
  }

 private:
  double height_, tan_radial_, tan_lateral_standing_, tan_lateral_walking_, max_radial_, scale_;
};

// B-Human's percept noise model at distance d (mm) from the camera's foot point.
inline PerceptSigma percept_sigma(const PerceptionParams& p, double distance_mm, bool walking) {
  return PerceptNoiseModel(p).sigma(distance_mm, walking);
}

// A Kalman filter over (x, y, vx, vy) in the field frame with the rolling model's mean motion.
class BallModel {
 public:
  // Starts the filter at a field-frame position measurement with its 2x2 covariance.
  void init(Vec2 z, const double r[3], double velocity_sigma) {
    state_ = {z, {0.0, 0.0}};
    for (auto& row : p_) for (double& e : row) e = 0.0;
    p_[0][0] = r[0]; p_[0][1] = p_[1][0] = r[1]; p_[1][1] = r[2];
    p_[2][2] = p_[3][3] = velocity_sigma * velocity_sigma;
  }

  // Process noise of a prediction over dt seconds with white acceleration of sigma (mm/s^2):
  // the position-position, position-velocity and velocity-velocity terms of Q.
  struct ProcessNoise {
    double dt, q_pp, q_pv, q_vv;
    ProcessNoise(double step_s, double accel_sigma)
        : dt(step_s),
          q_pp(0.25 * step_s * step_s * step_s * step_s * accel_sigma * accel_sigma),
          q_pv(0.5 * step_s * step_s * step_s * accel_sigma * accel_sigma),
          q_vv(step_s * step_s * accel_sigma * accel_sigma) {}
  };

  // Predicts dt seconds ahead with the rolling model and white-acceleration process noise.
  void predict(const BallPhysics& physics, double dt, double accel_sigma) { predict(physics, ProcessNoise(dt, accel_sigma)); }

  // Predicts one step of precomputed process noise ahead.
  void predict(const BallPhysics& physics, const ProcessNoise& noise) {
    const double dt = noise.dt, q_pp = noise.q_pp, q_pv = noise.q_pv, q_vv = noise.q_vv;
    physics.advance(state_, dt);
    // P <- F P F^T + Q with F = [I dt I; 0 I], on the upper triangle (P is symmetric).
    double(&p)[4][4] = p_;
    // Position-position block: Ppp + dt (Ppv + Pvp) + dt^2 Pvv.
    p[0][0] += dt * (2.0 * p[0][2] + dt * p[2][2]) + q_pp;
    p[0][1] += dt * (p[0][3] + p[1][2] + dt * p[2][3]);
    p[1][1] += dt * (2.0 * p[1][3] + dt * p[3][3]) + q_pp;
    // Position-velocity block: Ppv + dt Pvv.
    p[0][2] += dt * p[2][2] + q_pv;
    p[0][3] += dt * p[2][3];
    p[1][2] += dt * p[2][3];
    p[1][3] += dt * p[3][3] + q_pv;
    p[2][2] += q_vv;
    p[3][3] += q_vv;
  }

  // Fuses a position measurement z with covariance r = (r_xx, r_xy, r_yy).
  void update(Vec2 z, const double r[3]) {
    double(&p)[4][4] = p_;
    // S = H P H^T + R, H selects the position.
    const double s00 = p[0][0] + r[0], s01 = p[0][1] + r[1], s11 = p[1][1] + r[2];
    const double det = s00 * s11 - s01 * s01;
    if (!(det > 0.0)) return;
    const double inv_det = 1.0 / det;
    const double i00 = s11 * inv_det, i01 = -s01 * inv_det, i11 = s00 * inv_det;
    // Column i of P H^T is (P[i][0], P[i][1]); read from the upper triangle.
    const double c[4][2] = {{p[0][0], p[0][1]}, {p[0][1], p[1][1]}, {p[0][2], p[1][2]}, {p[0][3], p[1][3]}};
    double k[4][2];
    for (int i = 0; i < 4; ++i) {
      k[i][0] = c[i][0] * i00 + c[i][1] * i01;
      k[i][1] = c[i][0] * i01 + c[i][1] * i11;
    }
    const double ex = z.x - state_.position.x, ey = z.y - state_.position.y;
    state_.position.x += k[0][0] * ex + k[0][1] * ey;
    state_.position.y += k[1][0] * ex + k[1][1] * ey;
    state_.velocity.x += k[2][0] * ex + k[2][1] * ey;
    state_.velocity.y += k[3][0] * ex + k[3][1] * ey;
    // P <- P - K (H P): entry (i, j) loses K[i] . (P[0][j], P[1][j]) = K[i] . c[j].
    for (int i = 0; i < 4; ++i)
      for (int j = i; j < 4; ++j) p[i][j] -= k[i][0] * c[j][0] + k[i][1] * c[j][1];
  }

  // Covariance entry (i, j) of (x, y, vx, vy), mm^2, mm^2/s, mm^2/s^2.
  double covariance(int i, int j) const { return i <= j ? p_[i][j] : p_[j][i]; }
  // Position variance trace, mm^2 (for diagnostics).
  double position_variance() const { return p_[0][0] + p_[1][1]; }

  // Field-frame estimate (mm, mm/s).
  const BallState& state() const { return state_; }

 private:
  BallState state_;
  double p_[4][4] = {};  // covariance; only the upper triangle is kept up to date
};

// The keeper's perception: percept generation, the ball model and the previous camera frame
// (the catching state needs the ball's previous position).
class Perception {
 public:
  explicit Perception(const PerceptionParams& params = {})
      : params_(params), noise_(params), frame_noise_(1.0 / params.camera_rate_hz, params.process_accel_sigma_mm_s2) {}

  const PerceptionParams& params() const { return params_; }
  double frame_period_s() const { return 1.0 / params_.camera_rate_hz; }

  // Starts a new episode from a first percept of the true ball (field frame).
  void start(const BallState& true_ball, const Pose2& keeper, bool walking, Rng& rng) {
    double r[3];
    last_percept_ = make_percept(true_ball.position, keeper, walking, rng, r);
    model_.init(last_percept_, r, params_.initial_velocity_sigma_mm_s);
    previous_estimate_ = model_.state();
    previous_percept_ = last_percept_;
    last_true_ = previous_true_ = true_ball.position;
  }

  // One camera frame: predicts the ball model over the frame period and fuses a new percept.
  void frame(const BallState& true_ball, const Pose2& keeper, bool walking, const BallPhysics& physics, Rng& rng) {
    double r[3];
    const Vec2 z = make_percept(true_ball.position, keeper, walking, rng, r);
    previous_estimate_ = model_.state();
    previous_percept_ = last_percept_;
    previous_true_ = last_true_;
    model_.predict(physics, frame_noise_);
    model_.update(z, r);
    last_percept_ = z;
    last_true_ = true_ball.position;
  }

  const BallModel& model() const { return model_; }
  // Filtered ball, field frame.
  const BallState& estimate() const { return model_.state(); }
  const BallState& previous_estimate() const { return previous_estimate_; }
  // Where the ball model now believes the ball was one frame ago: its current estimate rolled
  // back one frame under the rolling model (a fixed-lag smoothed position). Unlike the previous
  // frame's filtered estimate, its difference to the current estimate is the filter's velocity
  // rather than the filter's noise, which at 1-2 m is as large as a frame's ball motion.
  Vec2 smoothed_previous_position(double deceleration) const {
    const BallState& b = model_.state();
    const double speed = b.velocity.norm();
    const double dt = frame_period_s();
    if (speed <= 0.0) return b.position;
    // p(t - dt) = p - v dt + a_vec dt^2 / 2 with a_vec = -deceleration * v / |v|.
    return b.position - b.velocity * (dt + 0.5 * deceleration * dt * dt / speed);
  }
  // Last raw percept of the ball position, field frame.
  Vec2 last_percept() const { return last_percept_; }
  Vec2 previous_percept() const { return previous_percept_; }
  // True ball position at the last and the previous camera frame (the noise-free view).
  Vec2 last_true() const { return last_true_; }
  Vec2 previous_true() const { return previous_true_; }

 private:
  // Samples a percept of the ball at `ball` (field frame) and writes its covariance to r.
  Vec2 make_percept(Vec2 ball, const Pose2& keeper, bool walking, Rng& rng, double r[3]) const {
    const Vec2 rel = ball - keeper.position;
    const double d = rel.norm();
    const PerceptSigma sigma = noise_.sigma(d, walking);
    // Unit ray towards the ball; noise along and across it.
    const Vec2 ray = d > 1e-9 ? rel * (1.0 / d) : Vec2{std::cos(keeper.theta), std::sin(keeper.theta)};
    const Vec2 across{-ray.y, ray.x};
    const double sr2 = std::max(sigma.radial_mm * sigma.radial_mm, 1.0);
    const double sl2 = std::max(sigma.lateral_mm * sigma.lateral_mm, 1.0);
    r[0] = sr2 * ray.x * ray.x + sl2 * across.x * across.x;
    r[1] = sr2 * ray.x * ray.y + sl2 * across.x * across.y;
    r[2] = sr2 * ray.y * ray.y + sl2 * across.y * across.y;
    if (params_.percept_noise_scale == 0.0) return ball;
    return ball + ray * (sigma.radial_mm * rng.normal()) + across * (sigma.lateral_mm * rng.normal());
  }

  PerceptionParams params_;
  PerceptNoiseModel noise_;
  BallModel::ProcessNoise frame_noise_;  // the ball model's process noise over one frame
  BallModel model_;
  BallState previous_estimate_;
  Vec2 last_percept_;
  Vec2 previous_percept_;
  Vec2 last_true_;
  Vec2 previous_true_;
};

}  // namespace splkeeper::sim
