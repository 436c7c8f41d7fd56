// The automatic mode of Section 6: a trajectory generator that replaces the operator, and the mix
// of both — the operator drives while engaged; when not, the robot treats the listed areas.
//
// The paper gives only the idea ("details omitted for brevity"). What we chose:
// - A treatment area is a polyline of points in B (m) to be followed at `speed`, typically on or
//   slightly inside the surface (Level 2 keeps the tool eps_d above it, as for the operator).
// - The generator runs each segment with a trapezoidal speed profile (rest to rest, bounded speed
//   and acceleration) and waits `dwell` seconds at every point: the reference and its first two
//   derivatives stay bounded, so the finite differences of Table 1 see no steps.
// - Before an area starts, the generator adds a transfer from wherever the tool is: up to
//   `clearance` above the first point (along `approach_axis`), across, then down onto it.
// - Mixing: while the operator is engaged the operator's reference goes through and automatic
//   treatment pauses; on release the generator plans a new transfer from the tool's position to
//   where the interrupted area resumes (the start of its current segment). An area is done when
//   its last point is reached; the next one follows. After the last area the tool retreats
//   `clearance` along the approach axis and the reference stays there.
// - Each area waits for the tool: at the end of the transfer onto its first point the plan holds
//   until the tool is within `follow_tolerance` of it (Level 2 slows the last millimetres of the
//   approach by design).
// Sample() allocates nothing; Plan() and AddArea() allocate and run on the main thread.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace avt::control {

struct TrajectoryLimits {
  double speed = 0.02;         // m/s, along a treatment path (paper's polishing speeds)
  double transfer_speed = 0.05;  // m/s, of transfers between areas
  double acceleration = 0.1;   // m/s^2
  double dwell = 0.5;          // s, at every point of an area
  double clearance = 0.05;     // m, transfer height above the first point of an area
  // m: an area starts only when the tool is this close to its first point, so the path is not run
  // ahead of a tool that Level 2 is still slowing down on its way to the surface (0: no wait). It
  // must exceed eps_d plus how deep inside the surface the path lies.
  double follow_tolerance = 0.005;
};

struct ReferenceSample {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();      // m
  Eigen::Vector3d p_dot = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d p_ddot = Eigen::Vector3d::Zero(); // m/s^2
  bool done = true;  // past the end of the plan
};

// A sequence of rest-to-rest straight segments with trapezoidal speed, and waits.
class TrajectoryGenerator {
 public:
  // Replaces the plan: from `start`, through `points`, resting `dwell` s at each (not at start).
  void Plan(const Eigen::Vector3d& start, const std::vector<Eigen::Vector3d>& points, double speed,
            double acceleration, double dwell);
  // Appends to the plan (same rules), from its last point.
  void Append(const std::vector<Eigen::Vector3d>& points, double speed, double acceleration, double dwell);
  // The reference at `t` seconds since the plan started. [rt]
  ReferenceSample Sample(double t) const;
  double duration() const { return segments_.empty() ? 0.0 : segments_.back().t0 + segments_.back().duration; }
  // Index of the segment running at t (-1 before, size() after).
  int SegmentAt(double t) const;
  // The last instant of a segment (its end, just before the next begins).
  double EndOf(int segment) const {
    const auto& s = segments_[static_cast<size_t>(segment)];
    return s.t0 + s.duration * (1.0 - 1e-12) - 1e-12;
  }
  // The tag of a segment (what AddArea/Plan gave it).
  int tag(int segment) const { return segments_[static_cast<size_t>(segment)].tag; }
  int size() const { return static_cast<int>(segments_.size()); }
  void set_next_tag(int tag) { next_tag_ = tag; }

 private:
  struct Segment {
    Eigen::Vector3d from, to;
    double t0 = 0.0;        // start time
    double duration = 0.0;  // motion plus the dwell at `to`
    double t_accel = 0.0, t_cruise = 0.0, v_peak = 0.0, a = 0.0, length = 0.0, dwell = 0.0;
    int tag = 0;
  };
  void AddSegment(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double speed, double acceleration,
                  double dwell);
  std::vector<Segment> segments_;
  int next_tag_ = 0;
};

// Operator when engaged, listed areas when not.
class AutomaticMode {
 public:
  explicit AutomaticMode(const TrajectoryLimits& limits = {}, Eigen::Vector3d approach_axis = Eigen::Vector3d::UnitZ());

  // Adds an area (a polyline in B) to the queue. [main-thread]
  void AddArea(std::vector<Eigen::Vector3d> points);
  int areas_done() const { return areas_done_; }
  int areas_total() const { return static_cast<int>(areas_.size()); }
  bool automatic() const { return running_; }

  // One period: the reference for the controller. `tool` is the measured tool position; when the
  // operator is engaged `operator_ref` is passed through. Returns false when there is nothing to
  // do (not engaged and no area was ever given): the controller should then hold. Allocates only when it
  // (re)plans after the operator releases. [rt when no replanning]
  bool Reference(double t, bool engaged, const Eigen::Vector3d& operator_ref, const Eigen::Vector3d& tool,
                 ReferenceSample* out);

 private:
  void PlanFrom(double t, const Eigen::Vector3d& tool);

  TrajectoryLimits limits_;
  Eigen::Vector3d up_;
  std::vector<std::vector<Eigen::Vector3d>> areas_;
  int areas_done_ = 0;
  int resume_point_ = 0;  // index of the point of the current area to resume from
  bool running_ = false;
  bool was_engaged_ = true;
  double plan_time_ = 0.0;   // s, the plan's own clock
  double last_t_ = 0.0;
  TrajectoryGenerator plan_;
};

}  // namespace avt::control
