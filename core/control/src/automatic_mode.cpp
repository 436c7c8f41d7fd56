#include "avt/control/automatic_mode.h"

#include <algorithm>
#include <cmath>

namespace avt::control {

void TrajectoryGenerator::AddSegment(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double speed,
                                     double acceleration, double dwell) {
  Segment s;
  s.from = from;
  s.to = to;
  s.length = (to - from).norm();
  s.a = acceleration;
  s.dwell = dwell;
  s.tag = next_tag_;
  // trapezoid, or a triangle when the segment is too short to reach `speed`
  s.v_peak = std::min(speed, std::sqrt(s.length * acceleration));
  s.t_accel = s.v_peak / acceleration;
  s.t_cruise = s.v_peak > 0.0 ? (s.length - s.v_peak * s.t_accel) / s.v_peak : 0.0;
  s.t0 = segments_.empty() ? 0.0 : segments_.back().t0 + segments_.back().duration;
  s.duration = 2.0 * s.t_accel + std::max(0.0, s.t_cruise) + dwell;
  segments_.push_back(s);
}

void TrajectoryGenerator::Plan(const Eigen::Vector3d& start, const std::vector<Eigen::Vector3d>& points,
                               double speed, double acceleration, double dwell) {
  segments_.clear();
  Eigen::Vector3d from = start;
  for (const auto& p : points) {
    AddSegment(from, p, speed, acceleration, dwell);
    from = p;
  }
}

void TrajectoryGenerator::Append(const std::vector<Eigen::Vector3d>& points, double speed, double acceleration,
                                 double dwell) {
  if (segments_.empty()) return Plan(points.empty() ? Eigen::Vector3d::Zero() : points.front(), points, speed,
                                     acceleration, dwell);
  Eigen::Vector3d from = segments_.back().to;
  for (const auto& p : points) {
    AddSegment(from, p, speed, acceleration, dwell);
    from = p;
  }
}

int TrajectoryGenerator::SegmentAt(double t) const {
  if (segments_.empty() || t < 0.0) return -1;
  for (int i = 0; i < size(); ++i) {
    const auto& s = segments_[static_cast<size_t>(i)];
    if (t < s.t0 + s.duration) return i;
  }
  return size();
}

ReferenceSample TrajectoryGenerator::Sample(double t) const {
  ReferenceSample out;
  if (segments_.empty()) return out;
  const int index = SegmentAt(t);
  if (index < 0) {
    out.p = segments_.front().from;
    out.done = false;
    return out;
  }
  if (index >= size()) {
    out.p = segments_.back().to;
    return out;
  }
  const Segment& s = segments_[static_cast<size_t>(index)];
  out.done = false;
  const double tau = t - s.t0;
  const Eigen::Vector3d dir = s.length > 0.0 ? Eigen::Vector3d((s.to - s.from) / s.length) : Eigen::Vector3d::Zero();
  const double t1 = s.t_accel, t2 = s.t_accel + std::max(0.0, s.t_cruise), t3 = t2 + s.t_accel;
  double dist, vel, acc;
  if (tau < t1) {
    dist = 0.5 * s.a * tau * tau;
    vel = s.a * tau;
    acc = s.a;
  } else if (tau < t2) {
    dist = 0.5 * s.a * t1 * t1 + s.v_peak * (tau - t1);
    vel = s.v_peak;
    acc = 0.0;
  } else if (tau < t3) {
    const double r = t3 - tau;
    dist = s.length - 0.5 * s.a * r * r;
    vel = s.a * r;
    acc = -s.a;
  } else {  // dwelling at the point
    dist = s.length;
    vel = 0.0;
    acc = 0.0;
  }
  out.p = s.from + dir * dist;
  out.p_dot = dir * vel;
  out.p_ddot = dir * acc;
  return out;
}

AutomaticMode::AutomaticMode(const TrajectoryLimits& limits, Eigen::Vector3d approach_axis)
    : limits_(limits), up_(approach_axis.normalized()) {}

void AutomaticMode::AddArea(std::vector<Eigen::Vector3d> points) {
  if (!points.empty()) areas_.push_back(std::move(points));
}

void AutomaticMode::PlanFrom(double t, const Eigen::Vector3d& tool) {
  plan_time_ = 0.0;
  last_t_ = t;
  running_ = false;
  if (areas_done_ >= areas_total()) return;
  const auto& area = areas_[static_cast<size_t>(areas_done_)];
  const Eigen::Vector3d first = area[static_cast<size_t>(resume_point_)];
  // transfer: up to the clearance height above the first point, across, and down onto it
  const double lift = std::max(0.0, (first + limits_.clearance * up_ - tool).dot(up_));
  const Eigen::Vector3d above_tool = tool + lift * up_;
  const Eigen::Vector3d above_first = first + limits_.clearance * up_;
  plan_.set_next_tag(-1);  // transfer
  plan_.Plan(tool, {above_tool, above_first, first}, limits_.transfer_speed, limits_.acceleration, 0.0);
  for (int a = areas_done_; a < areas_total(); ++a) {
    const auto& points = areas_[static_cast<size_t>(a)];
    const int from = a == areas_done_ ? resume_point_ + 1 : 0;
    if (a > areas_done_) {  // transfer between areas
      plan_.set_next_tag(-1);
      const Eigen::Vector3d last = areas_[static_cast<size_t>(a - 1)].back();
      plan_.Append({last + limits_.clearance * up_, points.front() + limits_.clearance * up_, points.front()},
                   limits_.transfer_speed, limits_.acceleration, 0.0);
    }
    for (int i = from; i < static_cast<int>(points.size()); ++i) {
      plan_.set_next_tag(a * 10000 + i);  // area a, arriving at point i
      plan_.Append({points[static_cast<size_t>(i)]}, limits_.speed, limits_.acceleration, limits_.dwell);
    }
  }
  // retreat from the last point, and stay there
  plan_.set_next_tag(-1);
  plan_.Append({areas_.back().back() + limits_.clearance * up_}, limits_.transfer_speed, limits_.acceleration, 0.0);
  running_ = true;
}

bool AutomaticMode::Reference(double t, bool engaged, const Eigen::Vector3d& operator_ref,
                              const Eigen::Vector3d& tool, ReferenceSample* out) {
  if (engaged) {
    if (running_) {
      // remember where the interrupted area resumes: the start of the segment now running
      const int segment = plan_.SegmentAt(plan_time_);
      if (segment >= 0 && segment < plan_.size() && plan_.tag(segment) >= 0) {
        const int tag = plan_.tag(segment);
        areas_done_ = tag / 10000;
        resume_point_ = std::max(0, tag % 10000 - 1);
      }
    }
    running_ = false;
    was_engaged_ = true;
    out->p = operator_ref;
    out->p_dot.setZero();
    out->p_ddot.setZero();
    out->done = false;
    return true;
  }
  if (was_engaged_) {
    was_engaged_ = false;
    PlanFrom(t, tool);
  }
  if (!running_) return false;
  // an area starts only once the tool has arrived at its first point: the plan's clock waits at
  // the end of a transfer until the tool is within follow_tolerance of the reference
  const double dt = std::max(0.0, t - last_t_);
  last_t_ = t;
  const int now = plan_.SegmentAt(plan_time_);
  const int next = plan_.SegmentAt(plan_time_ + dt);
  const bool enters_area = now >= 0 && now < plan_.size() && next != now && next < plan_.size() &&
                           plan_.tag(now) < 0 && plan_.tag(next) >= 0;
  if (enters_area && limits_.follow_tolerance > 0.0 &&
      (tool - plan_.Sample(plan_.EndOf(now)).p).norm() > limits_.follow_tolerance) {
    plan_time_ = plan_.EndOf(now);
  } else {
    plan_time_ += dt;
  }
  *out = plan_.Sample(plan_time_);
  // count finished areas as the plan passes their last point
  const int segment = plan_.SegmentAt(plan_time_);
  if (segment >= plan_.size()) {
    areas_done_ = areas_total();
    return true;  // retreated: keep the tool where the plan ended
  }
  if (segment > 0 && plan_.tag(segment) < 0 && plan_.tag(segment - 1) >= 0) {
    areas_done_ = plan_.tag(segment - 1) / 10000 + 1;
    resume_point_ = 0;
  }
  return true;
}

}  // namespace avt::control
