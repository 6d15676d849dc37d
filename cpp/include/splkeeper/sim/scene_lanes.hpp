// What the batch envs' lanes of every situation share (free_roll_lanes.hpp: the ball rolls free
// while the keeper stands; walk_lanes.hpp: the keeper walks while the ball rests).
//
// A scene whose next steps are that simple lives in structure-of-arrays lanes across steps: the
// lanes, not the scene, hold its state, so that such a step touches no scene. A batch env's step
// runs over the whole batch: `prepare` finds whose step stays in its situation; once the batch
// env has marked the lanes that step here (`set_stepping`), `run` steps them in lane loops (see
// lanes.hpp). Every other step hands the scene its state back (`release`) and is stepped by the
// task itself; the scene then returns to the lanes (`adopt`). Each scene sees the operations of
// its own step in its own order, so a batch gives a single env's bits.
//
// A task plugs in with hooks (e.g. CatchFreeRollHooks, PositionWalkHooks): which of its scenes
// may enter, which action steps here, its lane state (a struct with `visit_fields`), and lane
// functions for its reward and observation.
#pragma once

#include <cstddef>
#include <vector>

#include "splkeeper/sim/lanes.hpp"
#include "splkeeper/sim/perception_lanes.hpp"
#include "splkeeper/sim/rng_lanes.hpp"
#include "splkeeper/sim/scene.hpp"

namespace splkeeper::sim {

// Scene::substep of a frame without contacts, in the scene's order: the keeper (its motion
// clock, then `walk`: its walk and the carpet's bounds), then `roll`: the ball, then the clock.
template <class Walk, class Roll>
SPLKEEPER_LANE_INLINE void quiet_substep(double dt, double& motion_time_s, double& time_s, Walk&& walk, Roll&& roll) {
  motion_time_s += dt;
  walk();
  roll();
  time_s += dt;
}

// The lanes' perception (with the next frame's inputs) and generators, and which lanes step here.
class PerceivingLanes {
 public:
  void resize(int n) {
    perception_.resize(n);
    rng_.resize(n);
    stepping_.resize(static_cast<std::size_t>(n));
  }
  // A scene's perception and generator into lane i, and back.
  void load(int i, const Scene& scene) {
    perception_.load(i, scene.perception().state());
    rng_.load(i, scene.rng());
  }
  void store(int i, Scene& scene) const {
    perception_.store(i, scene.perception().state());
    rng_.store(i, scene.rng());
  }
  // Marks whether lane i steps here this step (every lane, each step, before `run`).
  void set_stepping(int i, bool stepping) { stepping_[i] = stepping ? 1.0 : 0.0; }

 protected:
  // The percept noise of the next frame of the lanes in [first, end) that step here, from the
  // generator each holds for its scene, as `Perception::draw_percept_noise` draws it.
  void draw_noise(const CameraFrameConstants& camera, int first, int end, LaneIsa isa) {
    if (camera.noise_scale == 0.0) return;  // exact percepts: the noise stays zero
    rng_.normal_pairs(first, end, stepping_.data(), perception_.input([](CameraFrameInput& in) -> double& { return in.n1; }),
                      perception_.input([](CameraFrameInput& in) -> double& { return in.n2; }), isa);
  }

  PerceptionLanes perception_;
  RngLanes rng_;
  std::vector<double> stepping_;  // 1 where the lane steps here this step
};

}  // namespace splkeeper::sim
