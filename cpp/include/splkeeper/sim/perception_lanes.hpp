// Perception of many scenes at once: the batch envs carry each scene's `PerceptionState` in
// structure-of-arrays lanes through a step's camera frames and run `perception_frame` over all
// lanes in one loop (see lanes.hpp), which gives the same bits as each scene's own frame.
#pragma once

#include <cstddef>
#include <vector>

#include "splkeeper/sim/lanes.hpp"
#include "splkeeper/sim/perception.hpp"

namespace splkeeper::sim {

class PerceptionLanes {
 public:
  int size() const { return static_cast<int>(x_.size()); }

  // Room for n lanes.
  void resize(int n) {
    for (std::vector<double>* column : columns()) column->resize(static_cast<std::size_t>(n));
  }

  // Copies a scene's perception state into lane i, and back.
  void load(int i, const PerceptionState& s) {
    const BallModelState& m = s.model;
    const PerceptionMemory& r = s.memory;
    x_[i] = m.x; y_[i] = m.y; vx_[i] = m.vx; vy_[i] = m.vy;
    p00_[i] = m.p00; p01_[i] = m.p01; p02_[i] = m.p02; p03_[i] = m.p03;
    p11_[i] = m.p11; p12_[i] = m.p12; p13_[i] = m.p13;
    p22_[i] = m.p22; p23_[i] = m.p23; p33_[i] = m.p33;
    pex_[i] = r.previous_estimate.position.x; pey_[i] = r.previous_estimate.position.y;
    pevx_[i] = r.previous_estimate.velocity.x; pevy_[i] = r.previous_estimate.velocity.y;
    zx_[i] = r.last_percept.x; zy_[i] = r.last_percept.y;
    pzx_[i] = r.previous_percept.x; pzy_[i] = r.previous_percept.y;
    tx_[i] = r.last_true.x; ty_[i] = r.last_true.y;
    ptx_[i] = r.previous_true.x; pty_[i] = r.previous_true.y;
  }
  void store(int i, PerceptionState& s) const {
    BallModelState& m = s.model;
    PerceptionMemory& r = s.memory;
    m.x = x_[i]; m.y = y_[i]; m.vx = vx_[i]; m.vy = vy_[i];
    m.p00 = p00_[i]; m.p01 = p01_[i]; m.p02 = p02_[i]; m.p03 = p03_[i];
    m.p11 = p11_[i]; m.p12 = p12_[i]; m.p13 = p13_[i];
    m.p22 = p22_[i]; m.p23 = p23_[i]; m.p33 = p33_[i];
    r.previous_estimate = {{pex_[i], pey_[i]}, {pevx_[i], pevy_[i]}};
    r.last_percept = {zx_[i], zy_[i]};
    r.previous_percept = {pzx_[i], pzy_[i]};
    r.last_true = {tx_[i], ty_[i]};
    r.previous_true = {ptx_[i], pty_[i]};
  }

  // The keeper's part of the inputs, for lanes whose keeper comes from `WalkLanes`.
  struct KeeperInputs {
    double *kx, *ky, *kc, *ks, *tan_lateral;
  };
  KeeperInputs keeper_inputs() { return {kx_.data(), ky_.data(), kc_.data(), ks_.data(), tl_.data()}; }

  void set_input(int i, const CameraFrameInput& in) {
    bx_[i] = in.bx; by_[i] = in.by; kx_[i] = in.kx; ky_[i] = in.ky; kc_[i] = in.kc; ks_[i] = in.ks;
    tl_[i] = in.tan_lateral; n1_[i] = in.n1; n2_[i] = in.n2;
  }

  // One camera frame in lanes [0, n), or in [first, first + count), on the best instruction set
  // up to `isa` (see lanes.hpp; tests compare them all).
  void frame(const CameraFrameConstants& k, int n, LaneIsa isa = LaneIsa::kAvx512) { frame(k, 0, n, isa); }
  void frame(const CameraFrameConstants& k, int first, int count, LaneIsa isa = LaneIsa::kAvx512) {
    const Columns c = pointers();
    const int end = first + count;
    run_lane_loop(isa, [&]() SPLKEEPER_LANE_LAMBDA { frame_body(k, c, first, end); });
  }

  // Raw column pointers, so that a lane loop sees plain arrays (other lane loops run
  // `perception_frame` on lane i through `model(i)` and `memory(i)`).
  struct Columns {
    double *x, *y, *vx, *vy, *p00, *p01, *p02, *p03, *p11, *p12, *p13, *p22, *p23, *p33;
    double *pex, *pey, *pevx, *pevy, *zx, *zy, *pzx, *pzy, *tx, *ty, *ptx, *pty;
    double *bx, *by, *kx, *ky, *kc, *ks, *tl, *n1, *n2;  // the frame's inputs
  };

  // Lane i of the columns seen as a `BallModelState` and a `PerceptionMemoryRef`.
  struct ModelRef {
    double &x, &y, &vx, &vy, &p00, &p01, &p02, &p03, &p11, &p12, &p13, &p22, &p23, &p33;
  };
  struct MemoryRef {
    double &previous_estimate_x, &previous_estimate_y, &previous_estimate_vx, &previous_estimate_vy;
    double &last_percept_x, &last_percept_y, &previous_percept_x, &previous_percept_y;
    double &last_true_x, &last_true_y, &previous_true_x, &previous_true_y;
  };
  SPLKEEPER_LANE_INLINE static ModelRef model(const Columns& c, int i) {
    return {c.x[i],   c.y[i],   c.vx[i],  c.vy[i],  c.p00[i], c.p01[i], c.p02[i],
            c.p03[i], c.p11[i], c.p12[i], c.p13[i], c.p22[i], c.p23[i], c.p33[i]};
  }
  SPLKEEPER_LANE_INLINE static MemoryRef memory(const Columns& c, int i) {
    return {c.pex[i], c.pey[i], c.pevx[i], c.pevy[i], c.zx[i], c.zy[i],
            c.pzx[i], c.pzy[i], c.tx[i],   c.ty[i],   c.ptx[i], c.pty[i]};
  }

  Columns pointers() {
    return {x_.data(),   y_.data(),   vx_.data(),  vy_.data(),  p00_.data(), p01_.data(), p02_.data(),
            p03_.data(), p11_.data(), p12_.data(), p13_.data(), p22_.data(), p23_.data(), p33_.data(),
            pex_.data(), pey_.data(), pevx_.data(), pevy_.data(), zx_.data(), zy_.data(), pzx_.data(),
            pzy_.data(), tx_.data(), ty_.data(), ptx_.data(), pty_.data(), bx_.data(), by_.data(),
            kx_.data(), ky_.data(), kc_.data(), ks_.data(), tl_.data(), n1_.data(), n2_.data()};
  }

 private:

  // The loop the compiler vectorises: lanes never alias one another.
  SPLKEEPER_LANE_INLINE static void frame_body(const CameraFrameConstants& k, const Columns& c, int first, int end) {
    const CameraFrameConstants kk = k;
    SPLKEEPER_LANE_LOOP
    for (int i = first; i < end; ++i) {
      perception_frame(kk, c.bx[i], c.by[i], c.kx[i], c.ky[i], c.kc[i], c.ks[i], c.tl[i], c.n1[i], c.n2[i],
                       model(c, i), memory(c, i));
    }
  }

  std::vector<std::vector<double>*> columns() {
    return {&x_,   &y_,   &vx_,  &vy_,  &p00_, &p01_, &p02_, &p03_, &p11_, &p12_, &p13_, &p22_,
            &p23_, &p33_, &pex_, &pey_, &pevx_, &pevy_, &zx_, &zy_, &pzx_, &pzy_, &tx_, &ty_,
            &ptx_, &pty_, &bx_,  &by_,  &kx_,  &ky_,  &kc_,  &ks_,  &tl_,  &n1_,  &n2_};
  }

  // Ball model (estimate and covariance upper triangle).
  std::vector<double> x_, y_, vx_, vy_, p00_, p01_, p02_, p03_, p11_, p12_, p13_, p22_, p23_, p33_;
  // Memory: previous estimate, last and previous percept, last and previous true ball.
  std::vector<double> pex_, pey_, pevx_, pevy_, zx_, zy_, pzx_, pzy_, tx_, ty_, ptx_, pty_;
  // Frame inputs.
  std::vector<double> bx_, by_, kx_, ky_, kc_, ks_, tl_, n1_, n2_;
};

}  // namespace splkeeper::sim
