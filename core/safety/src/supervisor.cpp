#include "avt/safety/supervisor.h"

#include <cmath>

namespace avt::safety {

const char* StateName(State state) {
  switch (state) {
    case State::kFar: return "far";
    case State::kNear: return "near";
    case State::kEngaged: return "engaged";
    case State::kCollision: return "collision";
    case State::kRetreat: return "retreat";
    case State::kStopped: return "stopped";
  }
  return "unknown";
}

Rgb StateColor(State state) {
  switch (state) {
    case State::kFar: return {38, 110, 235};      // blue
    case State::kNear: return {46, 204, 64};      // green
    case State::kEngaged: return {20, 110, 36};   // the darker tone of the green
    case State::kCollision: return {225, 25, 25}; // red
    case State::kRetreat: return {255, 140, 0};   // orange
    case State::kStopped: return {150, 60, 200};  // purple (ours: a watchdog or the abort)
  }
  return {0, 0, 0};
}

const char* StreamName(Stream stream) {
  switch (stream) {
    case Stream::kRobotState: return "robot_state";
    case Stream::kWrench: return "wrench";
    case Stream::kVision: return "vision";
    case Stream::kHaptic: return "haptic";
    case Stream::kOperatorLink: return "operator_link";
  }
  return "unknown";
}

namespace {

// Static reason texts: one per stream and fault, so that Step() never formats a string.
const char* FaultReason(Stream stream, StreamFault fault) {
  static const char* const kText[kNumStreams][6] = {
      {"", "watchdog: robot_state late", "watchdog: robot_state stale", "watchdog: robot_state not finite",
       "watchdog: robot_state never seen", "watchdog: robot_state device fault"},
      {"", "watchdog: wrench late", "watchdog: wrench stale", "watchdog: wrench not finite",
       "watchdog: wrench never seen", "watchdog: wrench device fault"},
      {"", "watchdog: vision late", "watchdog: vision stale", "watchdog: vision not finite",
       "watchdog: vision never seen", "watchdog: vision device fault"},
      {"", "watchdog: haptic late", "watchdog: haptic stale", "watchdog: haptic not finite",
       "watchdog: haptic never seen", "watchdog: haptic device fault"},
      {"", "watchdog: operator_link late", "watchdog: operator_link stale", "watchdog: operator_link not finite",
       "watchdog: operator_link never seen", "watchdog: operator_link device fault"},
  };
  return kText[static_cast<int>(stream)][static_cast<int>(fault)];
}

}  // namespace

Supervisor::Supervisor(const SupervisorParams& params) : params_(params) {}

void Supervisor::Watch(Stream stream, double period_s, double timeout_s, double max_age_s, bool from_first_sample) {
  auto& w = watchdogs_[static_cast<int>(stream)];
  w.Configure(period_s, timeout_s, max_age_s);
  w.SetFromFirstSample(from_first_sample);
  w.Arm(0.0);
}

void Supervisor::Start(double now_s) {
  for (auto& w : watchdogs_) {
    if (w.armed()) w.Arm(now_s);
  }
  out_ = SupervisorOutput{};
  rearm_ = true;
  transitions_ = 0;
  last_transition_s_ = now_s;
}

void Supervisor::Enter(State state, double now_s) {
  if (out_.state == state) return;
  out_.state = state;
  ++transitions_;
  last_transition_s_ = now_s;
}

State Supervisor::Idle(const SupervisorInput& in) const {
  return (in.stylus - in.tool).norm() <= params_.engage_distance ? State::kNear : State::kFar;
}

const SupervisorOutput& Supervisor::Step(const SupervisorInput& in) {
  const double now = in.time_s;
  if (!in.deadman && in.deadman_known) rearm_ = false;
  out_.p_ref = in.tool;
  out_.engaged = false;
  out_.feedback = false;
  out_.stop = StopKind::kControlled;
  out_.reason = "";
  out_.fault = StreamFault::kNone;

  // 1. the abort and the watchdogs come first: nothing else matters while they hold
  // The first fault in this order is the one reported. The stylus's samples reach the robot's site
  // through the operator link: a lost link starves both streams, and the link is the cause.
  static constexpr Stream kOrder[kNumStreams] = {Stream::kRobotState, Stream::kWrench, Stream::kVision,
                                                 Stream::kOperatorLink, Stream::kHaptic};
  for (int i = 0; i < kNumStreams && out_.fault == StreamFault::kNone; ++i) {
    const StreamFault f = watchdogs_[static_cast<int>(kOrder[i])].Check(now);
    if (f != StreamFault::kNone) {
      out_.fault = f;
      out_.fault_stream = kOrder[i];
    }
  }
  if (aborted_ || out_.fault != StreamFault::kNone || in.vision_stop || in.external_stop) {
    Enter(State::kStopped, now);
    rearm_ = rearm_ || in.deadman;
    if (aborted_) {
      out_.stop = StopKind::kHold;
      out_.reason = "abort";
    } else if (in.external_stop) {
      out_.reason = in.external_stop;  // a controlled stop: the run is ending
    } else if (out_.fault == StreamFault::kNone) {
      out_.reason = in.vision_stop;
    } else {
      // without a robot state the controller cannot brake: the host holds the last position
      out_.stop = out_.fault_stream == Stream::kRobotState ? StopKind::kHold : StopKind::kControlled;
      out_.reason = FaultReason(out_.fault_stream, out_.fault);
    }
    return out_;
  }
  if (out_.state == State::kStopped) Enter(Idle(in), now);  // the cause is gone; rearm_ still holds

  // 2. the F/T sensor
  const double force = in.force_valid ? in.force.norm() : 0.0;
  const bool over = in.force_valid && force > params_.force_threshold;
  if (over && out_.state != State::kCollision && out_.state != State::kRetreat) {
    collision_point_ = in.tool;
    collision_direction_ = in.force / force;  // pushes the tool away from what it met
    Enter(State::kCollision, now);
    rearm_ = rearm_ || in.deadman;
  }
  if (out_.state == State::kCollision || out_.state == State::kRetreat) {
    const bool released = !in.force_valid || force < params_.release_ratio * params_.force_threshold;
    if (released) {
      Enter(Idle(in), now);  // the force is back under the threshold: blue or green, not engaged
      rearm_ = rearm_ || in.deadman;
    } else {
      const double away = (in.stylus - collision_point_).dot(collision_direction_);
      if (out_.state == State::kCollision && in.deadman && away > params_.retreat_epsilon) {
        Enter(State::kRetreat, now);
      } else if (out_.state == State::kRetreat && !in.deadman) {
        Enter(State::kCollision, now);
      }
      if (out_.state == State::kRetreat) {
        // retreat only: no reference beyond the plane of the collision point
        out_.p_ref = in.stylus + std::max(0.0, -away) * collision_direction_;
        out_.engaged = true;
        out_.feedback = true;
        out_.stop = StopKind::kNone;
      } else {
        out_.reason = "collision: F/T force above the threshold";
      }
      return out_;
    }
  }

  // 3. engagement
  if (out_.state == State::kEngaged) {
    if (in.deadman) {
      out_.p_ref = in.stylus;
      out_.engaged = true;
      out_.feedback = true;
      out_.stop = StopKind::kNone;
      return out_;
    }
    Enter(Idle(in), now);  // the deadman released: the controller brings the robot to rest
  }
  const State idle = Idle(in);
  Enter(idle, now);
  if (idle == State::kNear && in.deadman && !rearm_) {
    Enter(State::kEngaged, now);
    out_.p_ref = in.stylus;
    out_.engaged = true;
    out_.feedback = true;
    out_.stop = StopKind::kNone;
    return out_;
  }
  // a deadman pressed away from the tool must be released before it can engage
  if (in.deadman && idle == State::kFar) rearm_ = true;
  return out_;
}

}  // namespace avt::safety
