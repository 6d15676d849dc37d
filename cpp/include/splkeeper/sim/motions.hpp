// The keeper's motions as data: each a list of timed phases that say what the keeper may do and
// where its body lies on the ground. The state machine (Keeper), the ball-keeper contact tests
// (Scene, free_roll_frame), the reach bounds, the baselines and the renderer read this table.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "splkeeper/sim/params.hpp"

namespace splkeeper::sim {

// The values of the motions in the table (the `keeper` config section). Defaults are the paper
// preset: B-Human's standing footprint, the paper's block timing and B-Human's side jumps.
// B-Human's values are from `Config/Robots/Default/keyframeMotionEngine.cfg` (keyframe
// durations), `InterceptBall.cpp` (how long a motion is held) and `SimulatedRobot2D.cpp`.
struct MotionParams {
  double footprint_half_depth_mm = 50.0;  // along the heading, every motion but the lying jump
  double stand_half_width_mm = 80.0;      // feet apart while standing or walking
  double block_half_width_mm = 200.0;     // legs fully spread
  // Genuflect: from-stand transition, legs spreading (the width grows linearly), held spread,
  // legs closing (recover), standing up from sitting. A zero-length phase is left out.
  double block_from_stand_s = 0.0;
  double block_spread_s = 0.35;
  double block_down_s = 1.15;
  double block_recover_s = 0.5;
  double block_stand_up_s = 0.0;
  // Side jump (B-Human's keeperJumpLeft, mirrored for the right): the start, the fall that carries
  // the body to the side, lying, getting up. The lying body is a rectangle beside the keeper.
  double jump_start_s = 0.13;      // jumpLeftFromStand: 130 ms
  double jump_fall_s = 0.37;       // the body lies to the side at 0.5 s (SimulatedRobot2D)
  double jump_down_s = 2.5;        // on the ground until 3 s after the start (SimulatedRobot2D)
  double jump_get_up_s = 4.301;    // get-up from the back: back + backTipOver + fromSitting
  double jump_body_offset_mm = 300.0;      // the body's centre beside the keeper's (SimulatedRobot2D: 0.3 m)
  double jump_body_half_length_mm = 300.0;  // so the body reaches InterceptBall's jumpRadius 600 mm
  double jump_body_half_depth_mm = 100.0;   // the lying torso's half thickness (assumption)
  // Whether the jumps may be started (B-Human's keeperJumpingOn). Off, their rows stay in the
  // table but do not widen the scene's reach bound: the Catch and Position tasks offer no jump.
  int side_jumps = 0;
};

template <class V>
void visit_params(MotionParams& p, V&& v) {
  v("footprint_half_depth_mm", p.footprint_half_depth_mm, 1.0, 500.0, "footprint half-depth along the heading, mm");
  v("stand_half_width_mm", p.stand_half_width_mm, 1.0, 1000.0, "footprint half-width standing, mm");
  v("block_half_width_mm", p.block_half_width_mm, 1.0, 2000.0, "footprint half-width with legs spread, mm");
  v("block_from_stand_s", p.block_from_stand_s, 0.0, 5.0, "genuflect: transition out of the stand, s");
  v("block_spread_s", p.block_spread_s, 0.0, 5.0, "genuflect: legs spreading to the full block, s");
  v("block_down_s", p.block_down_s, 0.0, 30.0, "genuflect: held with spread legs, s");
  v("block_recover_s", p.block_recover_s, 0.0, 30.0, "genuflect: legs closing, s");
  v("block_stand_up_s", p.block_stand_up_s, 0.0, 30.0, "genuflect: standing up with closed legs, s");
  v("jump_start_s", p.jump_start_s, 0.0, 5.0, "side jump: start before the body moves, s");
  v("jump_fall_s", p.jump_fall_s, 0.0, 5.0, "side jump: body falling to the side, s");
  v("jump_down_s", p.jump_down_s, 0.0, 30.0, "side jump: lying on the ground, s");
  v("jump_get_up_s", p.jump_get_up_s, 0.0, 30.0, "side jump: getting up, s");
  v("jump_body_offset_mm", p.jump_body_offset_mm, 0.0, 2000.0, "side jump: lying body's centre beside the keeper, mm");
  v("jump_body_half_length_mm", p.jump_body_half_length_mm, 1.0, 2000.0, "side jump: lying body's half length, mm");
  v("jump_body_half_depth_mm", p.jump_body_half_depth_mm, 1.0, 500.0, "side jump: lying body's half thickness, mm");
  v("side_jumps", p.side_jumps, 0, 1, "1: the side jumps may be started (0: their rows are inert)");
}

// The keeper's body on the ground: a rectangle in the keeper's frame (x forward, y left, mm)
// centred at (forward_mm, lateral_mm), so that one side may differ from the other.
struct Footprint {
  double half_depth_mm = 0.0;  // along the heading
  double half_width_mm = 0.0;  // across it
  double forward_mm = 0.0;
  double lateral_mm = 0.0;

  Footprint grown(double margin_mm) const {
    return {half_depth_mm + margin_mm, half_width_mm + margin_mm, forward_mm, lateral_mm};
  }
  // Distance of the farthest corner from the keeper's centre, mm.
  double farthest_mm() const {
    return std::hypot(std::abs(forward_mm) + half_depth_mm, std::abs(lateral_mm) + half_width_mm);
  }
};

// The footprint a fraction f in [0, 1] of the way from a to b (each side moves linearly).
inline Footprint interpolate(const Footprint& a, const Footprint& b, double f) {
  return {a.half_depth_mm + (b.half_depth_mm - a.half_depth_mm) * f,
          a.half_width_mm + (b.half_width_mm - a.half_width_mm) * f, a.forward_mm + (b.forward_mm - a.forward_mm) * f,
          a.lateral_mm + (b.lateral_mm - a.lateral_mm) * f};
}

// The smallest rectangle holding both.
inline Footprint bounding_box(const Footprint& a, const Footprint& b) {
  const double x0 = std::min(a.forward_mm - a.half_depth_mm, b.forward_mm - b.half_depth_mm);
  const double x1 = std::max(a.forward_mm + a.half_depth_mm, b.forward_mm + b.half_depth_mm);
  const double y0 = std::min(a.lateral_mm - a.half_width_mm, b.lateral_mm - b.half_width_mm);
  const double y1 = std::max(a.lateral_mm + a.half_width_mm, b.lateral_mm + b.half_width_mm);
  return {0.5 * (x1 - x0), 0.5 * (y1 - y0), 0.5 * (x0 + x1), 0.5 * (y0 + y1)};
}

// A phase lasting until another motion starts.
inline constexpr double kUntilNextMotion = std::numeric_limits<double>::infinity();

// One timed phase of a motion.
struct MotionPhase {
  std::string name;  // the keeper's state while in it (bindings, renderer)
  double duration_s;
  bool can_walk;         // walk commands are followed
  bool can_act;          // another motion may start
  Footprint start, end;  // at the phase's start and end; linear in between
};

// A motion: its phases in order; after the last one the keeper stands (kMotionStand).
struct Motion {
  std::string name;
  std::vector<MotionPhase> phases;
  bool offered = true;  // may be started; a row not offered adds nothing to the reach bound
};

// The rows of the standard table, by index.
enum MotionId : int { kMotionStand = 0, kMotionGenuflect = 1, kMotionJumpLeft = 2, kMotionJumpRight = 3 };

// The state name of a walk-capable phase while the keeper walks.
inline const char* const kWalkingStateName = "walking";

// The standard motions with the values of a config. A new motion is a row here (and a MotionId)
// plus its values in MotionParams and the presets.
inline std::vector<Motion> standard_motions(const MotionParams& p) {
  const Footprint stand{p.footprint_half_depth_mm, p.stand_half_width_mm};
  const Footprint spread{p.footprint_half_depth_mm, p.block_half_width_mm};
  // A row's phases without the zero-length ones (the paper's block has no from-stand phase).
  const auto row = [](const char* name, std::vector<MotionPhase> phases) {
    phases.erase(std::remove_if(phases.begin(), phases.end(), [](const MotionPhase& f) { return f.duration_s == 0.0; }),
                 phases.end());
    return Motion{name, std::move(phases)};
  };
  // A side jump whose lying body's centre is `lateral_mm` to the keeper's left.
  const auto jump = [&](const char* name, double lateral_mm) {
    const Footprint lying{p.jump_body_half_depth_mm, p.jump_body_half_length_mm, 0.0, lateral_mm};
    Motion m = row(name, {{"blocking", p.jump_start_s, false, false, stand, stand},
                      {"blocking", p.jump_fall_s, false, false, stand, lying},
                      {"down", p.jump_down_s, false, false, lying, lying},
                      {"getting_up", p.jump_get_up_s, false, false, lying, stand}});
    m.offered = p.side_jumps != 0;
    return m;
  };
  return {
      {"stand", {{"standing", kUntilNextMotion, true, true, stand, stand}}},
      // B-Human's genuflect, the paper's block: spread legs, hold, close them, stand up.
      row("genuflect", {{"blocking", p.block_from_stand_s, false, false, stand, stand},
                        {"blocking", p.block_spread_s, false, false, stand, spread},
                        {"down", p.block_down_s, false, false, spread, spread},
                        {"getting_up", p.block_recover_s, false, false, spread, stand},
                        {"getting_up", p.block_stand_up_s, false, false, stand, stand}}),
      jump("jump_left", p.jump_body_offset_mm),
      jump("jump_right", -p.jump_body_offset_mm),
  };
}

// The motions a keeper can make, with the bounds the contact tests derive from them.
class MotionTable {
 public:
  // Refuses a table whose first row is not a lasting, walk-capable stand.
  explicit MotionTable(std::vector<Motion> motions) : motions_(std::move(motions)) {
    if (motions_.empty() || motions_[kMotionStand].phases.size() != 1 ||
        motions_[kMotionStand].phases[0].duration_s != kUntilNextMotion || !motions_[kMotionStand].phases[0].can_walk)
      fail("motion table: row ", static_cast<int>(kMotionStand), " must be one walk-capable phase until the next motion");
    for (const Motion& m : motions_) {
      if (m.phases.empty()) fail("motion table: motion '", m.name, "' has no phases");
      // Every footprint of the motion and the standing one that follows it.
      Footprint box = standing();
      for (const MotionPhase& phase : m.phases) {
        if (!(phase.duration_s >= 0.0)) fail("motion table: phase '", phase.name, "' has duration ", phase.duration_s);
        box = bounding_box(bounding_box(box, phase.start), phase.end);
      }
      bounds_.push_back(box);
      if (m.offered) reach_mm_ = std::max(reach_mm_, box.farthest_mm());
    }
  }
  explicit MotionTable(const MotionParams& p) : MotionTable(standard_motions(p)) {}

  int size() const { return static_cast<int>(motions_.size()); }
  const Motion& operator[](int id) const { return motions_[id]; }
  bool offered(int id) const { return motions_[id].offered; }
  // The standing (and walking) keeper's footprint.
  const Footprint& standing() const { return motions_[kMotionStand].phases[0].start; }
  // The box holding every footprint of a motion and of the standing keeper after it.
  const Footprint& bounds(int id) const { return bounds_[id]; }
  // Farthest from the keeper's centre that any footprint of an offered motion reaches, mm.
  double reach_mm() const { return reach_mm_; }

 private:
  std::vector<Motion> motions_;
  std::vector<Footprint> bounds_;
  double reach_mm_ = 0.0;
};

}  // namespace splkeeper::sim
