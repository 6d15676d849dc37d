// Walk-only frames of many scenes at once (see Scene::walk_only_ahead): the keeper's walk, the
// carpet's bounds and the clock, run over structure-of-arrays lanes (see lanes.hpp) with the
// arithmetic of the scene's own sub-step. Each frame also hands the keeper's pose and gait to
// the perception lanes' inputs.
#pragma once

#include <cstddef>
#include <vector>

#include "splkeeper/sim/keeper.hpp"
#include "splkeeper/sim/lanes.hpp"
#include "splkeeper/sim/perception_lanes.hpp"
#include "splkeeper/sim/scene.hpp"

namespace splkeeper::sim {

class WalkLanes {
 public:
  // What one walk-only frame needs besides the lanes: the same for every scene of a config.
  struct Constants {
    KeeperParams keeper;
    double frame_s;
    double carpet_half_length_mm, carpet_half_width_mm;
    double tan_lateral_standing, tan_lateral_walking;
  };
  // Where a frame writes the keeper's position, heading cosine and sine and the lateral angle
  // error's tangent for its gait: the perception lanes' input columns.
  using KeeperOutputs = PerceptionLanes::KeeperInputs;

  int size() const { return static_cast<int>(x_.size()); }
  void resize(int n) {
    for (std::vector<double>* column : columns()) column->resize(static_cast<std::size_t>(n));
  }

  void load(int i, const Scene::WalkOnlyState& s) {
    const WalkState& w = s.walk;
    x_[i] = w.x; y_[i] = w.y; theta_[i] = w.theta; c_[i] = w.cos_theta; s_[i] = w.sin_theta;
    vx_[i] = w.vx; vy_[i] = w.vy; vtheta_[i] = w.vtheta; cx_[i] = w.cx; cy_[i] = w.cy; ctheta_[i] = w.ctheta;
    walking_[i] = w.walking; motion_time_[i] = w.motion_time_s; time_[i] = s.time_s;
  }
  void store(int i, Scene::WalkOnlyState& s) const {
    s.walk = {x_[i], y_[i], theta_[i], c_[i], s_[i], vx_[i], vy_[i], vtheta_[i], cx_[i], cy_[i], ctheta_[i],
              walking_[i], motion_time_[i]};
    s.time_s = time_[i];
  }

  // Lane i's walk command (robot frame: mm/s, mm/s, rad/s), already clipped to the limits.
  void set_command(int i, const WalkVelocity& v) {
    cx_[i] = v.x;
    cy_[i] = v.y;
    ctheta_[i] = v.theta;
  }

  // One walk-only frame in lanes [0, n), or in [first, first + count), on the best instruction
  // set up to `isa`.
  void frame(const Constants& k, int n, const KeeperOutputs& out, LaneIsa isa = LaneIsa::kAvx512) {
    frame(k, 0, n, out, isa);
  }
  void frame(const Constants& k, int first, int count, const KeeperOutputs& out, LaneIsa isa = LaneIsa::kAvx512) {
    const Columns c = pointers();
    const int end = first + count;
    run_lane_loop(isa, [&]() SPLKEEPER_LANE_LAMBDA { frame_body(k, c, first, end, out); });
  }

  // Raw column pointers, for other lane loops over the same lanes.
  struct Columns {
    double *x, *y, *theta, *c, *s, *vx, *vy, *vtheta, *cx, *cy, *ctheta, *walking, *motion_time, *time;
  };
  Columns pointers() {
    return {x_.data(),  y_.data(),  theta_.data(),  c_.data(),  s_.data(),       vx_.data(),          vy_.data(),
            vtheta_.data(), cx_.data(), cy_.data(), ctheta_.data(), walking_.data(), motion_time_.data(), time_.data()};
  }

 private:
  struct WalkRef {
    double &x, &y, &theta, &cos_theta, &sin_theta, &vx, &vy, &vtheta, &cx, &cy, &ctheta, &walking, &motion_time_s;
  };

  // Scene::substep for a walk-only frame: Keeper::advance, the carpet's bounds, the clock.
  SPLKEEPER_LANE_INLINE static void frame_body(const Constants& k, const Columns& columns, int first, int end,
                                               const KeeperOutputs& outputs) {
    // Local copies, so that the loop sees the pointers and constants as invariant.
    const Constants kk = k;
    const Columns c = columns;
    const KeeperOutputs out = outputs;
    const double dt = kk.frame_s, hl = kk.carpet_half_length_mm, hw = kk.carpet_half_width_mm;
    SPLKEEPER_LANE_LOOP
    for (int i = first; i < end; ++i) {
      c.motion_time[i] += dt;
      walk_step<true>(kk.keeper, dt,
                      WalkRef{c.x[i], c.y[i], c.theta[i], c.c[i], c.s[i], c.vx[i], c.vy[i], c.vtheta[i], c.cx[i],
                              c.cy[i], c.ctheta[i], c.walking[i], c.motion_time[i]});
      const double x = c.x[i], y = c.y[i];  // std::clamp's comparisons
      c.x[i] = x < -hl ? -hl : (hl < x ? hl : x);
      c.y[i] = y < -hw ? -hw : (hw < y ? hw : y);
      c.time[i] += dt;
      out.kx[i] = c.x[i];
      out.ky[i] = c.y[i];
      out.kc[i] = c.c[i];
      out.ks[i] = c.s[i];
      out.tan_lateral[i] = c.walking[i] != 0.0 ? kk.tan_lateral_walking : kk.tan_lateral_standing;
    }
  }
  std::vector<std::vector<double>*> columns() {
    return {&x_, &y_, &theta_, &c_, &s_, &vx_, &vy_, &vtheta_, &cx_, &cy_, &ctheta_, &walking_, &motion_time_, &time_};
  }

  std::vector<double> x_, y_, theta_, c_, s_, vx_, vy_, vtheta_, cx_, cy_, ctheta_, walking_, motion_time_, time_;
};

}  // namespace splkeeper::sim
