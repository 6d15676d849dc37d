// Bindings of the keeper's motion table (sim/motions.hpp): its rows for the renderer, the docs
// and the tests.
#include <nanobind/nanobind.h>
#include <nanobind/stl/string.h>

#include "config.hpp"
#include "splkeeper/sim/motions.hpp"

namespace nb = nanobind;
using namespace splkeeper;

namespace splkeeper::bindings {

namespace {

nb::dict footprint_dict(const sim::Footprint& f) {
  nb::dict d;
  d["half_depth_mm"] = f.half_depth_mm;
  d["half_width_mm"] = f.half_width_mm;
  d["forward_offset_mm"] = f.forward_mm;
  d["lateral_offset_mm"] = f.lateral_mm;
  return d;
}

}  // namespace

void bind_motions(nb::module_& m) {
  m.attr("KEEPER_WALKING_STATE") = sim::kWalkingStateName;
  m.def(
      "motion_table",
      [](nb::dict config) {
        const sim::MotionTable table(scene_config_from(config).keeper.motions);
        nb::list rows;
        for (int id = 0; id < table.size(); ++id) {
          nb::list phases;
          for (const sim::MotionPhase& p : table[id].phases) {
            nb::dict phase;
            phase["name"] = p.name;
            phase["duration_s"] = p.duration_s;
            phase["can_walk"] = p.can_walk;
            phase["can_act"] = p.can_act;
            phase["start"] = footprint_dict(p.start);
            phase["end"] = footprint_dict(p.end);
            phases.append(phase);
          }
          nb::dict row;
          row["name"] = table[id].name;
          row["phases"] = phases;
          row["bounds"] = footprint_dict(table.bounds(id));
          rows.append(row);
        }
        return rows;
      },
      nb::arg("config") = nb::dict(),
      "The keeper's motions for a config dict of sections: per motion its name, its phases (name, "
      "duration_s, can_walk, can_act, start and end footprints in the keeper frame, mm) and bounds.");
}

}  // namespace splkeeper::bindings
