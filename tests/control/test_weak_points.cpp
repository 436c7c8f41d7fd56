// The weak points of Table 1 taken literally, and the fixes of Mode::kRobust. Each fix has a
// test that passes with it and fails without it (the "without" run is asserted too, so a fix that
// stops mattering shows up here).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "door_sim.h"

using avt::control::ControllerParams;
using avt::control::Mode;
using avt::test::DoorSim;

namespace {

struct CrossingMetrics {
  double max_level_accel = 0;  // rad/s^2, what the levels ask for (before the limits)
  double max_joint_speed = 0;  // rad/s, of the command
  double max_lateral = 0;      // m, across the path (along the door's length)
  bool joint_limits_kept = true;
};

// The tool crosses the concave style line 40 mm above the door at 0.05 m/s: at that height the
// nearest point jumps from one side of the crease to the other and n turns ~14 deg in one period.
CrossingMetrics CrossStyleLine(const ControllerParams& params) {
  const auto chain = avt::test::Kr6Chain();
  DoorSim sim(chain, params);
  const double v0 = sim.vision.door.params().crease_v - 0.06;
  sim.StartAbove(0.0, v0, 0.04);
  const Eigen::Vector3d start = sim.tool();
  const Eigen::Vector3d across = sim.vision.X_BD.linear().col(1);  // the door's v direction in B
  CrossingMetrics m;
  for (int k = 0; k < 400; ++k) {
    sim.Run(0.01, [&](double t) { return Eigen::Vector3d(start + across * 0.05 * std::clamp(t - 0.5, 0.0, 2.4)); });
    m.max_level_accel = std::max(m.max_level_accel, sim.last.x_level[2].cwiseAbs().maxCoeff());
    m.max_joint_speed = std::max(m.max_joint_speed, sim.last.q_dot_c.cwiseAbs().maxCoeff());
    const Eigen::Vector3d e = sim.samples.back().p_ref - sim.samples.back().tool;
    m.max_lateral = std::max(m.max_lateral, std::abs(e.dot(sim.vision.X_BD.linear().col(0))));
    if (!chain.WithinPositionLimits(sim.last.q_c, 1e-9)) m.joint_limits_kept = false;
    for (int i = 0; i < 6; ++i) {
      if (std::abs(sim.last.q_dot_c[i]) > chain.joint(i).velocity + 1e-9) m.joint_limits_kept = false;
    }
  }
  return m;
}

struct CircleMetrics {
  double max_error = 0;      // m, position tracking after the ramp
  double max_yaw_drift = 0;  // rad
};

// Free space (the surface far away): the reference runs a circle of 8 cm radius at 0.5 Hz.
CircleMetrics Circle(const ControllerParams& params) {
  DoorSim sim(avt::test::Kr6Chain(), params);
  sim.StartAbove(0.0, 0.0, 0.25);
  const Eigen::Vector3d c = sim.tool();
  const Eigen::Vector3d n = -sim.vision.Normal(0.0, 0.0);
  sim.corrupt = [&](double, avt::control::ControllerInput* in) {
    in->d = 0.25;
    in->n = n;
  };
  const double r = 0.08, w = 2 * M_PI * 0.5;
  sim.Run(6.0, [&](double t) {
    const double ramp = std::min(1.0, t / 2.0);
    return Eigen::Vector3d(c + ramp * r * Eigen::Vector3d(std::cos(w * t) - 1, std::sin(w * t), 0));
  });
  CircleMetrics m;
  const double yaw0 = sim.samples.front().p[5];
  for (const auto& s : sim.samples) {
    m.max_yaw_drift = std::max(m.max_yaw_drift, std::abs(std::remainder(s.p[5] - yaw0, 2 * M_PI)));
    if (s.t > 4.0) m.max_error = std::max(m.max_error, (s.p_ref - s.tool).norm());
  }
  return m;
}

}  // namespace

TEST_CASE("Table 1 literally, crossing the style line: the robot is thrown") {
  ControllerParams paper;
  paper.mode = Mode::kPaperExact;
  paper.enforce_limits = false;  // Table 1 has no limits
  const auto literal = CrossStyleLine(paper);
  MESSAGE("paper_exact without limits: level acceleration " << literal.max_level_accel << " rad/s^2, lateral "
                                                            << literal.max_lateral * 1e3 << " mm");
  CHECK(literal.max_level_accel > 1000.0);
  CHECK(literal.max_lateral > 0.1);
  CHECK_FALSE(literal.joint_limits_kept);
  // the limits layer keeps every limit even for the literal controller
  paper.enforce_limits = true;
  CHECK(CrossStyleLine(paper).joint_limits_kept);
}

TEST_CASE("fix (a): the filtered orientation reference crosses the style line smoothly") {
  const auto fixed = CrossStyleLine(ControllerParams{});
  MESSAGE("robust: level acceleration " << fixed.max_level_accel << " rad/s^2, joint speed "
                                        << fixed.max_joint_speed << " rad/s, lateral " << fixed.max_lateral * 1e3 << " mm");
  CHECK(fixed.max_level_accel < 20.0);
  CHECK(fixed.max_lateral < 0.0005);
  CHECK(fixed.joint_limits_kept);
  ControllerParams without;
  without.filter_orientation_reference = false;
  CHECK(CrossStyleLine(without).max_level_accel > 100.0);
}

TEST_CASE("fix (b): J_dot q_dot keeps a fast circle on track") {
  const auto fixed = Circle(ControllerParams{});
  MESSAGE("circle with J_dot q_dot: max error " << fixed.max_error * 1e3 << " mm");
  CHECK(fixed.max_error < 0.005);
  ControllerParams without;
  without.include_jdot_qdot = false;
  const auto literal = Circle(without);
  MESSAGE("circle without J_dot q_dot: max error " << literal.max_error * 1e3 << " mm");
  CHECK(literal.max_error > 0.02);
}

TEST_CASE("fix (c): yaw is held, where Table 1 lets it drift") {
  const auto fixed = Circle(ControllerParams{});
  CHECK(fixed.max_yaw_drift < 0.002);
  ControllerParams without;
  without.hold_yaw = false;
  const auto drifting = Circle(without);
  MESSAGE("yaw drift over 6 s without hold_yaw: " << drifting.max_yaw_drift * 180 / M_PI << " deg");
  CHECK(drifting.max_yaw_drift > 0.05);
}

TEST_CASE("fix (f): the switching term along the sliding vector does not push the tool sideways") {
  const auto fixed = CrossStyleLine(ControllerParams{});
  CHECK(fixed.max_lateral < 0.0005);
  ControllerParams without;
  without.vector_switching = false;
  const auto per_axis = CrossStyleLine(without);
  MESSAGE("sign() per axis: lateral " << per_axis.max_lateral * 1e3 << " mm");
  // measured 1.23 mm since the limits scale a saturated solution as a whole (docs/CONTROLLER.md);
  // clipped joint by joint, the clipping added its own sideways push (over 5 mm)
  CHECK(per_axis.max_lateral > 0.001);
}

namespace {

struct DelayedPush {
  double min_d, mean_d, band;
};

// The operator pushes the reference 2 cm into the door (as in test_approach) on a robot whose
// reported state is `delay` periods old.
DelayedPush PushDelayed(const ControllerParams& params, int delay) {
  DoorSim sim(avt::test::Kr6Chain(), params);
  sim.delay_periods = delay;
  const double u = 0.10, v = -0.10;
  sim.StartAbove(u, v, 0.03);
  const Eigen::Vector3d start = sim.tool();
  const Eigen::Vector3d n = sim.vision.Normal(u, v);
  sim.Run(20.0, [&](double t) { return Eigen::Vector3d(start - n * 0.1 * std::min(t, 0.5)); });
  DelayedPush r{1e9, 0, 0};
  double lo = 1e9, hi = -1e9, sum = 0;
  int count = 0;
  for (const auto& s : sim.samples) {
    r.min_d = std::min(r.min_d, s.d);
    if (s.t > 15.0) {
      lo = std::min(lo, s.d);
      hi = std::max(hi, s.d);
      sum += s.d;
      ++count;
    }
  }
  r.mean_d = sum / count;
  r.band = hi - lo;
  return r;
}

}  // namespace

TEST_CASE("fix (h): Level 2 on the commanded velocity keeps the approach on a robot that reports late") {
  // a robot whose state reaches the controller 3 periods (30 ms) after the command that moved it:
  // what KUKA RSI at 12 ms gives (the state up to a cycle old, the command applied a cycle later,
  // then a cycle of motion). phi_d's K2 n^T J_v q_dot on the measured velocity, with the
  // one-period reaching law, is a velocity loop of gain 1/Ts through that delay: it limit-cycles,
  // and K2 = 2.5 s turns the cycle's approach speed into millimetres of height (measured here:
  // 3.2 / 5.4 / 7.1 / 9.5 mm above the door at 2 / 3 / 4 / 6 periods; on the command: 2.03 mm)
  ControllerParams on;
  on.approach_on_command = true;
  for (int delay : {3, 6}) {
    const auto fixed = PushDelayed(on, delay);
    const auto measured = PushDelayed(ControllerParams{}, delay);
    MESSAGE("delay " << delay << " periods: on the command d " << fixed.mean_d * 1e3 << " mm (min " << fixed.min_d * 1e3
                     << ", band " << fixed.band * 1e3 << "); on the measured velocity d " << measured.mean_d * 1e3
                     << " mm (band " << measured.band * 1e3 << ")");
    CHECK(fixed.min_d > 0.002 - 0.00005);
    CHECK(fixed.mean_d == doctest::Approx(0.002).epsilon(0.05));
    CHECK(fixed.band < 0.0002);
    CHECK(measured.mean_d > 0.005);  // the weak point is still there without the fix
  }
  // a robot that reports at once: the commanded velocity is the measured one, nothing changes
  const auto now_on = PushDelayed(on, 0), now_off = PushDelayed(ControllerParams{}, 0);
  CHECK(now_on.mean_d == doctest::Approx(now_off.mean_d).epsilon(1e-9));
}
