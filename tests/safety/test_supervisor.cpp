// Every transition of the supervisor, driven by a scripted sequence of inputs.
#include <cmath>
#include <string>

#include <doctest/doctest.h>

#include "avt/safety/supervisor.h"

using namespace avt::safety;

namespace {

struct Script {
  Supervisor sup;
  SupervisorInput in;
  double t = 0.0;
  Script() {
    sup.Watch(Stream::kHaptic, 0.001);
    sup.Watch(Stream::kWrench, 0.01);
    sup.Start(0.0);
    in.tool = {0.5, 0.0, 0.4};
    in.stylus = {0.5, 0.1, 0.4};  // 10 cm away
    in.force_valid = true;
  }
  // one step of 1 ms with every stream fresh (unless told)
  const SupervisorOutput& Step(bool feed_haptic = true, bool feed_wrench = true) {
    t += 0.001;
    in.time_s = t;
    if (feed_haptic) sup.Feed(Stream::kHaptic, t, t, true);
    if (feed_wrench) sup.Feed(Stream::kWrench, t, t, true);
    return sup.Step(in);
  }
  State Run(int steps) {
    for (int i = 0; i < steps; ++i) Step();
    return sup.state();
  }
  // the stylus at the tool, the deadman open for a step, then pressed: engaged
  State Engage() {
    in.stylus = in.tool;
    in.deadman = false;
    Run(1);
    in.deadman = true;
    return Run(1);
  }
};

}  // namespace

TEST_CASE("every state has its own documented colour") {
  CHECK(StateColor(State::kFar) == Rgb{38, 110, 235});
  CHECK(StateColor(State::kNear) == Rgb{46, 204, 64});
  CHECK(StateColor(State::kEngaged) == Rgb{20, 110, 36});
  CHECK(StateColor(State::kCollision) == Rgb{225, 25, 25});
  CHECK(StateColor(State::kRetreat) == Rgb{255, 140, 0});
  CHECK(StateColor(State::kStopped) == Rgb{150, 60, 200});
  for (int a = 0; a < kNumStates; ++a) {
    for (int b = a + 1; b < kNumStates; ++b) CHECK_FALSE(StateColor(State(a)) == StateColor(State(b)));
  }
}

TEST_CASE("engage, release, collision, retreat and back: every transition from a scripted sequence") {
  Script s;
  CHECK(s.Run(5) == State::kFar);
  CHECK(s.sup.output().stop == StopKind::kControlled);
  CHECK_FALSE(s.sup.output().engaged);

  // far with the deadman pressed: stays far, and arriving near with it held does not engage
  s.in.deadman = true;
  CHECK(s.Run(5) == State::kFar);
  s.in.stylus = {0.5, 0.01, 0.4};
  CHECK(s.Run(5) == State::kNear);
  s.in.deadman = false;
  CHECK(s.Run(2) == State::kNear);

  // near + deadman: engaged, the reference is the stylus, the feedback is on
  s.in.deadman = true;
  CHECK(s.Run(1) == State::kEngaged);
  CHECK(s.sup.output().engaged);
  CHECK(s.sup.output().feedback);
  CHECK(s.sup.output().stop == StopKind::kNone);
  CHECK(s.sup.output().p_ref.isApprox(s.in.stylus));
  // the robot lags: the stylus 10 cm away keeps it engaged
  s.in.stylus = {0.5, 0.1, 0.4};
  CHECK(s.Run(5) == State::kEngaged);

  // releasing the deadman: the controller stops the robot smoothly
  s.in.deadman = false;
  CHECK(s.Run(1) == State::kFar);
  CHECK(s.sup.output().stop == StopKind::kControlled);
  CHECK_FALSE(s.sup.output().engaged);
  s.in.stylus = {0.5, 0.0, 0.39};
  s.in.deadman = true;
  CHECK(s.Run(1) == State::kEngaged);

  // a collision: 30 N pushing the tool up (+z): red, stopped, no feedback
  s.in.force = {0.0, 0.0, 30.0};
  CHECK(s.Run(1) == State::kCollision);
  CHECK_FALSE(s.sup.output().engaged);
  CHECK_FALSE(s.sup.output().feedback);
  CHECK(s.sup.output().stop == StopKind::kControlled);
  CHECK(s.sup.collision_direction().isApprox(Eigen::Vector3d::UnitZ()));
  // pushing further into the collision (down) keeps it red
  s.in.stylus = {0.5, 0.0, 0.38};
  CHECK(s.Run(5) == State::kCollision);
  // moving away (up) by more than retreat_epsilon: orange, the robot follows
  s.in.stylus = {0.5, 0.0, 0.402};
  CHECK(s.Run(1) == State::kRetreat);
  CHECK(s.sup.output().engaged);
  CHECK(s.sup.output().p_ref.isApprox(s.in.stylus));
  // retreat only: a reference below the collision plane is clipped onto it, sideways is kept
  s.in.stylus = {0.52, 0.01, 0.35};
  CHECK(s.Run(1) == State::kRetreat);
  CHECK(s.sup.output().p_ref.z() == doctest::Approx(0.4));
  CHECK(s.sup.output().p_ref.x() == doctest::Approx(0.52));
  CHECK(s.sup.output().p_ref.y() == doctest::Approx(0.01));
  // letting go of the deadman while the force is still high: red again
  s.in.deadman = false;
  CHECK(s.Run(1) == State::kCollision);
  s.in.deadman = true;
  s.in.stylus = {0.5, 0.0, 0.41};
  CHECK(s.Run(1) == State::kRetreat);
  // under the threshold but above the release threshold (10 N): still retreating
  s.in.force = {0.0, 0.0, 15.0};
  CHECK(s.Run(5) == State::kRetreat);
  // the force falls under the release threshold: green (the stylus is near), not engaged though held
  s.in.force = {0.0, 0.0, 5.0};
  CHECK(s.Run(1) == State::kNear);
  CHECK_FALSE(s.sup.output().engaged);
  CHECK(s.Run(10) == State::kNear);
  s.in.deadman = false;
  s.Run(1);
  s.in.deadman = true;
  CHECK(s.Run(1) == State::kEngaged);

  // blue instead of green when the stylus ended far from the tool
  s.in.force = {0.0, 0.0, -25.0};
  CHECK(s.Run(1) == State::kCollision);
  s.in.stylus = {0.5, 0.0, 0.35};  // away from a downward push means down
  CHECK(s.Run(1) == State::kRetreat);
  s.in.force.setZero();
  CHECK(s.Run(1) == State::kFar);
}

TEST_CASE("a collision while idle turns red too, and a stream fault stops everything") {
  Script s;
  s.in.stylus = s.in.tool;
  CHECK(s.Run(2) == State::kNear);
  s.in.force = {40.0, 0.0, 0.0};  // something hits the resting robot
  CHECK(s.Run(1) == State::kCollision);
  s.in.force.setZero();
  CHECK(s.Run(1) == State::kNear);

  s.in.deadman = true;
  CHECK(s.Run(1) == State::kEngaged);
  // the haptic stream stops: stopped (purple) within 2 of its periods, the controller brakes
  double t0 = s.t;
  while (s.sup.state() == State::kEngaged && s.t < t0 + 0.1) s.Step(false, true);
  CHECK(s.sup.state() == State::kStopped);
  CHECK(s.t - t0 <= 0.002 + 1e-9);
  CHECK(s.sup.output().fault_stream == Stream::kHaptic);
  CHECK(s.sup.output().fault == StreamFault::kLate);
  CHECK(s.sup.output().stop == StopKind::kControlled);
  CHECK(std::string(s.sup.output().reason) == "watchdog: haptic late");
  // back: not engaged until the deadman has been released and pressed again
  CHECK(s.Run(5) == State::kNear);
  s.in.deadman = false;
  s.Run(1);
  s.in.deadman = true;
  CHECK(s.Run(1) == State::kEngaged);

  // the F/T sensor sends NaN: stopped within 2 of its 10 ms periods
  t0 = s.t;
  while (s.sup.state() == State::kEngaged && s.t < t0 + 0.1) {
    s.t += 0.001;
    s.in.time_s = s.t;
    s.sup.Feed(Stream::kHaptic, s.t, s.t, true);
    if (std::lround(s.t * 1000) % 10 == 0) s.sup.Feed(Stream::kWrench, s.t, s.t, false);
    s.sup.Step(s.in);
  }
  CHECK(s.sup.state() == State::kStopped);
  CHECK(s.t - t0 <= 0.02 + 1e-9);
  CHECK(s.sup.output().fault == StreamFault::kNotFinite);
  CHECK(s.sup.output().fault_stream == Stream::kWrench);
}

TEST_CASE("the abort always wins, holds the robot by the host, and stays until reset") {
  Script s;
  CHECK(s.Engage() == State::kEngaged);
  s.sup.Abort();
  CHECK(s.Run(1) == State::kStopped);
  CHECK(s.sup.output().stop == StopKind::kHold);
  CHECK(std::string(s.sup.output().reason) == "abort");
  s.in.deadman = false;
  CHECK(s.Run(100) == State::kStopped);
  s.sup.Reset();
  CHECK(s.Run(1) == State::kNear);
  s.in.deadman = true;
  CHECK(s.Run(1) == State::kEngaged);
  // a robot-state fault is also a host hold (the controller cannot brake without a state)
  Supervisor sup;
  sup.Watch(Stream::kRobotState, 0.002);
  sup.Start(0.0);
  SupervisorInput in;
  in.time_s = 0.01;
  CHECK(sup.Step(in).state == State::kStopped);
  CHECK(sup.output().fault == StreamFault::kNeverSeen);
  CHECK(sup.output().stop == StopKind::kHold);
  // the robot's own fault report (fresh, finite) is said as such, not as bad numbers
  Supervisor reported;
  reported.Watch(Stream::kRobotState, 0.002);
  reported.Start(0.0);
  reported.Feed(Stream::kRobotState, 0.001, 0.001, true);
  in.time_s = 0.001;
  CHECK(reported.Step(in).fault == StreamFault::kNone);
  reported.Feed(Stream::kRobotState, 0.002, 0.002, true, /*device_fault=*/true);
  in.time_s = 0.002;
  CHECK(reported.Step(in).state == State::kStopped);
  CHECK(reported.output().fault == StreamFault::kDeviceFault);
  CHECK(std::string(reported.output().reason) == "watchdog: robot_state device fault");
  CHECK(reported.output().stop == StopKind::kHold);
  // NaN in a state is not finite
  Supervisor nan;
  nan.Watch(Stream::kRobotState, 0.002);
  nan.Start(0.0);
  nan.Feed(Stream::kRobotState, 0.001, 0.001, false);
  in.time_s = 0.001;
  CHECK(nan.Step(in).fault == StreamFault::kNotFinite);
  CHECK(std::string(nan.output().reason) == "watchdog: robot_state not finite");
}

TEST_CASE("vision's stop (an intrusion, a workpiece being re-registered) stops while it lasts and needs a re-arm") {
  Script s;
  CHECK(s.Engage() == State::kEngaged);
  s.in.vision_stop = "intrusion: something unmodelled in the robot's workspace";
  CHECK(s.Run(1) == State::kStopped);
  CHECK(s.sup.output().stop == StopKind::kControlled);
  CHECK(!s.sup.output().engaged);
  CHECK(std::string(s.sup.output().reason) == s.in.vision_stop);
  CHECK(s.Run(50) == State::kStopped);
  // the cause goes away with the deadman still held: near, not engaged, until released and pressed
  s.in.vision_stop = nullptr;
  CHECK(s.Run(1) == State::kNear);
  CHECK(s.Run(10) == State::kNear);
  s.in.deadman = false;
  s.Run(1);
  s.in.deadman = true;
  CHECK(s.Run(1) == State::kEngaged);
  // a watchdog fault's reason wins over vision's (the more basic cause)
  s.in.vision_stop = "re-registering the workpiece";
  s.t += 0.05;  // the stylus stream goes late
  s.in.time_s = s.t;
  s.sup.Feed(Stream::kWrench, s.t, s.t, true);
  CHECK(s.sup.Step(s.in).state == State::kStopped);
  CHECK(s.sup.output().fault != StreamFault::kNone);
  CHECK(std::string(s.sup.output().reason) != s.in.vision_stop);
}

#include "avt/alloc_counter.h"

TEST_CASE("a supervisor period allocates nothing") {
  Script s;
  s.in.stylus = s.in.tool;
  avt::test::AllocationCounter counter;
  for (int k = 0; k < 1000; ++k) {
    s.in.deadman = (k / 100) % 2 == 1;
    s.in.force = Eigen::Vector3d(0, 0, (k % 300) > 250 ? 30.0 : 0.0);
    s.Step(k % 500 != 0, true);
  }
  CHECK(counter.count() == 0);
  CHECK(s.sup.transitions() > 5);
}

TEST_CASE("a deadman not yet known is no release: a robot site starting while it is held does not engage") {
  avt::safety::Supervisor sup{avt::safety::SupervisorParams{}};
  sup.Start(0.0);
  avt::safety::SupervisorInput in;
  in.tool = Eigen::Vector3d(0.5, 0.0, 0.3);
  in.stylus = in.tool;
  in.deadman = false;
  in.deadman_known = false;  // no command yet
  for (int k = 0; k < 10; ++k) {
    in.time_s = 0.01 * k;
    sup.Step(in);
  }
  in.deadman = in.deadman_known = true;  // the first command: held
  for (int k = 10; k < 20; ++k) {
    in.time_s = 0.01 * k;
    CHECK_FALSE(sup.Step(in).engaged);
  }
  in.deadman = false;  // released ...
  in.time_s = 0.2;
  sup.Step(in);
  in.deadman = true;  // ... and pressed: now it engages
  in.time_s = 0.21;
  CHECK(sup.Step(in).engaged);
}
