// Normal samples of many RNG streams at once: the batch envs hold the generators of the scenes
// they step in lanes (see lanes.hpp) and draw each frame's two percept-noise samples for all of
// them in one loop. Each lane draws exactly what its scene's own `Rng::normal` would: the loop
// runs the ziggurat's rectangle test, and a lane whose bits miss it (about 1 % of samples) keeps
// its old state and draws again from it with the scalar code.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "splkeeper/sim/lanes.hpp"
#include "splkeeper/sim/rng.hpp"

namespace splkeeper::sim {

class RngLanes {
 public:
  void resize(int n) {
    for (std::vector<std::uint64_t>& column : s_) column.resize(static_cast<std::size_t>(n));
    redo_.resize(static_cast<std::size_t>(n));
  }

  // Copies a generator's state into lane i, and back.
  void load(int i, const Rng& rng) {
    const Rng::State s = rng.state();
    for (int k = 0; k < 4; ++k) s_[k][i] = s.words[k];
  }
  void store(int i, Rng& rng) const { rng.set_state({{s_[0][i], s_[1][i], s_[2][i], s_[3][i]}}); }

  // Two standard normals, one after the other, from each lane i in [begin, end) with take[i] != 0,
  // into first[i] and second[i]; the other lanes keep their state, and their outputs are
  // overwritten with numbers that mean nothing.
  void normal_pairs(int begin, int end, const double* take, double* first, double* second,
                    LaneIsa isa = LaneIsa::kAvx512) {
    const Columns c{s_[0].data(), s_[1].data(), s_[2].data(), s_[3].data(), redo_.data()};
    run_lane_loop(isa, [&]() SPLKEEPER_LANE_LAMBDA { pairs_body(c, begin, end, take, first, second); });
    for (int i = begin; i < end; ++i) {
      if (redo_[i] == 0.0) continue;
      Rng rng(Rng::State{{s_[0][i], s_[1][i], s_[2][i], s_[3][i]}});
      first[i] = rng.normal();
      second[i] = rng.normal();
      load(i, rng);
    }
  }

 private:
  struct Columns {
    std::uint64_t *s0, *s1, *s2, *s3;
    double* redo;
  };

  SPLKEEPER_LANE_INLINE static void pairs_body(const Columns c, int begin, int end, const double* take, double* first,
                                               double* second) {
    const Rng::ZigguratTables& tables = Rng::ziggurat_tables();
    const double* const layer_x = tables.x;
    const double* const layer_ratio = tables.ratio;
    SPLKEEPER_LANE_LOOP
    for (int i = begin; i < end; ++i) {
      std::uint64_t s0 = c.s0[i], s1 = c.s1[i], s2 = c.s2[i], s3 = c.s3[i];
      double x1, x2;
      const bool hit1 = Rng::ziggurat_rectangle(layer_x, layer_ratio, Rng::xoshiro_next(s0, s1, s2, s3), x1);
      const bool hit2 = Rng::ziggurat_rectangle(layer_x, layer_ratio, Rng::xoshiro_next(s0, s1, s2, s3), x2);
      // 0/1 numbers rather than bools: GCC vectorises their arithmetic, not every bool mix.
      const double wanted = take[i] != 0.0 ? 1.0 : 0.0;
      const double hits = (hit1 ? 1.0 : 0.0) + (hit2 ? 1.0 : 0.0);
      const bool commit = wanted + hits == 3.0;
      c.s0[i] = commit ? s0 : c.s0[i];
      c.s1[i] = commit ? s1 : c.s1[i];
      c.s2[i] = commit ? s2 : c.s2[i];
      c.s3[i] = commit ? s3 : c.s3[i];
      // Unconditional, so that the table lookups are plain gathers.
      first[i] = x1;
      second[i] = x2;
      c.redo[i] = wanted - (commit ? 1.0 : 0.0);
    }
  }

  std::vector<std::uint64_t> s_[4];  // the generators' state words, one column each
  std::vector<double> redo_;  // 1 where a lane missed the rectangles and draws again
};

}  // namespace splkeeper::sim
