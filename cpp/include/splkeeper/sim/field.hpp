// SPL field geometry (SPL rules since 2020) in the field frame, mm.
#pragma once

#include <cmath>

#include "splkeeper/sim/geometry.hpp"
#include "splkeeper/sim/lanes.hpp"
#include "splkeeper/sim/params.hpp"

namespace splkeeper::sim {

// Field dimensions; defaults are the SPL rules since 2020.
struct FieldParams {
  double length_mm = 9000.0;                  // between the goal lines' centres
  double width_mm = 6000.0;                   // between the side lines' centres
  double line_width_mm = 50.0;
  double border_strip_mm = 700.0;
  double goal_inner_width_mm = 1500.0;        // between the posts' inner edges
  double goal_post_radius_mm = 50.0;
  double goal_depth_mm = 500.0;               // goal line to back net
  double goal_post_setback_mm = 0.0;          // post centres behind the goal line's centre
  double goal_area_depth_mm = 600.0;
  double goal_area_width_mm = 2200.0;
  double penalty_area_depth_mm = 1650.0;
  double penalty_area_width_mm = 4000.0;
  double penalty_mark_distance_mm = 1300.0;   // from the goal line
  double center_circle_diameter_mm = 1500.0;
};

template <class V>
void visit_params(FieldParams& p, V&& v) {
  v("length_mm", p.length_mm, 2000.0, 30000.0, "field length between goal lines, mm");
  v("width_mm", p.width_mm, 1000.0, 20000.0, "field width between side lines, mm");
  v("line_width_mm", p.line_width_mm, 0.0, 200.0, "field line width, mm");
  v("border_strip_mm", p.border_strip_mm, 0.0, 3000.0, "border strip outside the lines, mm");
  v("goal_inner_width_mm", p.goal_inner_width_mm, 200.0, 5000.0, "goal mouth between posts' inner edges, mm");
  v("goal_post_radius_mm", p.goal_post_radius_mm, 1.0, 200.0, "goal post radius, mm");
  v("goal_depth_mm", p.goal_depth_mm, 50.0, 2000.0, "goal depth (line to back net), mm");
  v("goal_post_setback_mm", p.goal_post_setback_mm, 0.0, 200.0, "post centres behind the goal line's centre, mm");
  v("goal_area_depth_mm", p.goal_area_depth_mm, 100.0, 3000.0, "goal area depth, mm");
  v("goal_area_width_mm", p.goal_area_width_mm, 200.0, 8000.0, "goal area width, mm");
  v("penalty_area_depth_mm", p.penalty_area_depth_mm, 100.0, 5000.0, "penalty area depth, mm");
  v("penalty_area_width_mm", p.penalty_area_width_mm, 200.0, 10000.0, "penalty area width, mm");
  v("penalty_mark_distance_mm", p.penalty_mark_distance_mm, 100.0, 5000.0, "penalty mark from goal line, mm");
  v("center_circle_diameter_mm", p.center_circle_diameter_mm, 100.0, 5000.0, "centre circle diameter, mm");
}

// Derived geometry of the own half: goal, areas and the lines that end an episode.
struct Field {
  FieldParams params;

  // x of the own goal line's centre (the own goal is at negative x).
  double goal_line_x() const { return -0.5 * params.length_mm; }
  // Half the goal mouth: the paper's goalRadius.
  double goal_radius() const { return 0.5 * params.goal_inner_width_mm; }
  // |y| of the post centres.
  double post_y() const { return goal_radius() + params.goal_post_radius_mm; }
  // x of the post centres (and the side nets' front ends).
  double post_x() const { return goal_line_x() - params.goal_post_setback_mm; }
  // Centre of the goal mouth on the goal line.
  Vec2 goal_center() const { return {goal_line_x(), 0.0}; }
  // Centre of the goal area.
  Vec2 goal_area_center() const { return {goal_line_x() + 0.5 * params.goal_area_depth_mm, 0.0}; }
  // True when a ball of the given radius is wholly over the own goal line inside the goal
  // (between the side nets, which hang from the posts' centres).
  bool ball_in_goal(Vec2 p, double ball_radius) const { return in_goal_at(p.x, p.y, ball_radius) != 0.0; }
  // True when a ball is wholly outside the field lines (and not in the goal).
  bool ball_out(Vec2 p, double ball_radius) const { return out_at(p.x, p.y, ball_radius) != 0.0; }

  // The two tests as 1 or 0 without branches, for SIMD lanes.
  SPLKEEPER_LANE_INLINE double in_goal_at(double x, double y, double ball_radius) const {
    return x < goal_line_x() - 0.5 * params.line_width_mm - ball_radius
               ? (x > goal_line_x() - params.goal_depth_mm ? (std::abs(y) < post_y() ? 1.0 : 0.0) : 0.0)
               : 0.0;
  }
  SPLKEEPER_LANE_INLINE double out_at(double x, double y, double ball_radius) const {
    const double margin = 0.5 * params.line_width_mm + ball_radius;
    const double past_far_or_side =
        x > -goal_line_x() + margin ? 1.0 : (std::abs(y) > 0.5 * params.width_mm + margin ? 1.0 : 0.0);
    return x < goal_line_x() - margin ? 1.0 - in_goal_at(x, y, ball_radius) : past_far_or_side;
  }
};

// Refuses field dimensions that contradict each other.
inline void check_field(FieldParams& p) {
  check_params("field", p);
  if (p.goal_area_width_mm <= p.goal_inner_width_mm + 2.0 * p.goal_post_radius_mm)
    fail("field.goal_area_width_mm = ", p.goal_area_width_mm, " must exceed the goal's outer width ",
         p.goal_inner_width_mm + 2.0 * p.goal_post_radius_mm);
  if (p.penalty_area_depth_mm <= p.goal_area_depth_mm)
    fail("field.penalty_area_depth_mm = ", p.penalty_area_depth_mm, " must exceed field.goal_area_depth_mm = ",
         p.goal_area_depth_mm);
  if (p.goal_area_width_mm > p.width_mm)
    fail("field.goal_area_width_mm = ", p.goal_area_width_mm, " exceeds field.width_mm = ", p.width_mm);
}

}  // namespace splkeeper::sim
