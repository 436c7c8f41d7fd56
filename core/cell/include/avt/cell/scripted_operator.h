// The scripted operator: a stand-in for the person at the haptic stylus in headless runs.
//
// The stylus position is the tool-position reference p_ref of Level 3; the deadman is the engage
// flag. Moves follow a minimum-jerk profile (s = 10 t^3 - 15 t^4 + 6 t^5, the shape of a human
// reaching movement) at the step's average speed, each after a 0.2 s reaction pause; a press
// pushes the stylus `depth` along -approach_axis the same way; a path is followed as one motion
// along its polyline, the arc length on a minimum-jerk profile (smooth start and stop, no halt at
// the vertices). Nothing teleports. A step with `at` starts no earlier than that time; a `return`
// brings the stylus back to where the tool is when the step starts (a person who looks at the
// robot), and the steps after it that are relative (presses) follow from there.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "avt/config/scenario_config.h"

namespace avt::cell {

class ScriptedOperator {
 public:
  static constexpr double kReactionTime = 0.2;  // s, before each move or press

  // The stylus starts at `start` (the tool, so that engaging is possible) with the deadman open.
  ScriptedOperator(const config::OperatorScript& script, const Eigen::Vector3d& start);

  // The stylus position (m, B) and the deadman at time t (s since the start), with the tool at
  // `tool` (m, B; for `return` steps). Call with non-decreasing t. Allocates nothing.
  void Sample(double t, const Eigen::Vector3d& tool, Eigen::Vector3d* stylus, bool* deadman);
  double duration() const { return segments_.empty() ? 0.0 : segments_.back().t1; }
  // The velocity reduction (paper Section 3.2) the operator has set by time t: 1 until a `slow`.
  double SpeedFactor(double t) const;

 private:
  struct Segment {
    double t0, t1;             // the motion runs over [t0, t1]
    Eigen::Vector3d from, to;  // stylus positions
    bool deadman;              // during and after the segment
    int path = -1;             // index into paths_ for a path motion
    bool relative = false;     // a press: moves with the segment before it
    bool to_tool = false;      // a return: `to` is taken from the tool when it starts
    bool captured = false;
  };
  void Capture(size_t i, const Eigen::Vector3d& tool);
  struct Path {
    std::vector<Eigen::Vector3d> points;  // from the start of the motion
    std::vector<double> length;           // cumulative arc length at each point
  };
  Eigen::Vector3d OnPath(const Path& path, double s) const;
  std::vector<std::pair<double, double>> speed_factors_;  // (from time, factor), in order
  std::vector<Path> paths_;
  std::vector<Segment> segments_;
  Eigen::Vector3d start_;
};

}  // namespace avt::cell
