// The stack in closed loop on the door: the approach constraint, orientation convergence, limits
// and holds.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "door_sim.h"

using avt::control::ControllerParams;
using avt::control::Mode;
using avt::test::DoorSim;
using avt::kinematics::JointVector;

namespace {

struct PushResult {
  double min_d, final_d, band, final_lateral;
};

// The operator pushes the reference 2 cm into the surface at 0.1 m/s, starting 3 cm above it.
PushResult Push(Mode mode, double u = 0.10, double v = -0.10) {
  ControllerParams params;
  params.mode = mode;
  DoorSim sim(avt::test::Kr6Chain(), params);
  sim.StartAbove(u, v, 0.03);
  const Eigen::Vector3d start = sim.tool();
  const Eigen::Vector3d n = sim.vision.Normal(u, v);
  sim.Run(20.0, [&](double t) { return Eigen::Vector3d(start - n * 0.1 * std::min(t, 0.5)); });
  PushResult r{1e9, 0, 0, 0};
  double lo = 1e9, hi = -1e9;
  for (const auto& s : sim.samples) {
    r.min_d = std::min(r.min_d, s.d);
    if (s.t > 15.0) {
      lo = std::min(lo, s.d);
      hi = std::max(hi, s.d);
    }
  }
  r.final_d = sim.samples.back().d;
  r.band = hi - lo;
  const Eigen::Vector3d offset = sim.tool() - sim.vision.SurfacePoint(u, v);
  r.final_lateral = (offset - offset.dot(n) * n).norm();
  MESSAGE("mode " << (mode == Mode::kRobust ? std::string("robust") : std::string("paper")) << ": min d " << r.min_d * 1e3
                  << " mm, final d " << r.final_d * 1e3 << " mm, band " << r.band * 1e3 << " mm, lateral "
                  << r.final_lateral * 1e3 << " mm");
  return r;
}

}  // namespace

TEST_CASE("pushing the reference 2 cm into the door: the tool stops eps_d above it") {
  // robust: the one-period-ahead reaching law of fix (g) never lets d below eps_d; the sliding
  // band (how far below eps_d d may go) is 0 by construction, 0.05 mm allowed for round-off
  const auto robust = Push(Mode::kRobust);
  CHECK(robust.min_d > 0.002 - 0.00005);
  CHECK(robust.final_d == doctest::Approx(0.002).epsilon(0.02));  // rests at eps_d (+-0.04 mm)
  CHECK(robust.band < 0.0005);
  CHECK(robust.final_lateral < 0.0001);
  // Table 1 literally: d stays above eps_d too, but the switching of u2 = 0.45 m/s^2 every
  // Ts = 10 ms chatters phi_d by up to u2 Ts = 4.5 mm, and the tool rests ~1.8 mm higher
  const auto paper = Push(Mode::kPaperExact);
  CHECK(paper.min_d > 0.002 - 0.0005);
  CHECK(paper.band < 0.0005);
  CHECK(paper.final_d > 0.003);
}

TEST_CASE("roll and pitch converge to the reference from n") {
  for (Mode mode : {Mode::kRobust, Mode::kPaperExact}) {
    ControllerParams params;
    params.mode = mode;
    DoorSim sim(avt::test::Kr6Chain(), params);
    sim.StartAbove(0.1, -0.1, 0.05, 10.0 * M_PI / 180.0);  // tool tilted 10 deg off the normal
    const Eigen::Vector3d start = sim.tool();
    sim.Run(10.0, [&](double) { return start; });
    double settle = -1.0, final_error = 0.0;
    for (size_t k = 0; k < sim.samples.size(); ++k) {
      const auto& s = sim.samples[k];
      double d;
      Eigen::Vector3d n;
      sim.vision.Measure(s.tool, &d, &n);
      const Eigen::Vector3d z = sim.chain().ForwardKinematics(s.q).linear().col(2);
      const double error = std::acos(std::clamp(z.dot(n), -1.0, 1.0));
      if (error > 0.5 * M_PI / 180.0) settle = -1.0;
      else if (settle < 0.0) settle = s.t;
      final_error = error;
    }
    MESSAGE(std::string(mode == Mode::kRobust ? "robust" : "paper_exact") << ": tool axis within 0.5 deg of n after "
                                                                << settle << " s; final error "
                                                                << final_error * 180 / M_PI << " deg");
    CHECK(settle > 0.0);
    CHECK(settle < 6.0);
    CHECK(final_error < 0.01 * M_PI / 180.0);
  }
}

TEST_CASE("references out of reach or through singularities give bounded motion within every limit") {
  const auto chain = avt::test::Kr6Chain();
  const Eigen::Vector3d targets[] = {{3.0, 0.5, 0.4},     // far out of reach: the arm stretches
                                     {0.0, 0.0, 0.9},     // on the A1 axis: shoulder singularity
                                     {0.3, -0.2, -1.0}};  // below the base, through the table
  for (const auto& target : targets) {
    for (Mode mode : {Mode::kRobust, Mode::kPaperExact}) {
      ControllerParams params;
      params.mode = mode;
      DoorSim sim(chain, params);
      sim.StartAbove(0.0, 0.0, 0.10);
      const Eigen::Vector3d start = sim.tool();
      // the surface is far: only levels 1 and 3 act; the reference ramps to the target in 2 s
      sim.corrupt = [](double, avt::control::ControllerInput* in) { in->d = 1.0; };
      sim.Run(8.0, [&](double t) { return Eigen::Vector3d(start + std::min(1.0, t / 2.0) * (target - start)); });
      const auto& a = sim.controller().acceleration_limits();
      bool kept = true;
      for (const auto& s : sim.samples) {
        kept = kept && s.q.allFinite() && chain.WithinPositionLimits(s.q, 1e-9);
        for (int i = 0; i < 6; ++i) {
          kept = kept && std::abs(s.q_dot[i]) <= chain.joint(i).velocity + 1e-9 &&
                 std::abs(s.q_ddot[i]) <= a[i] + 1e-9;
        }
      }
      INFO("target " << target.transpose() << (mode == Mode::kRobust ? " robust" : " paper_exact"));
      CHECK(kept);
    }
  }
}

TEST_CASE("NaN, missing or stale inputs hold the robot: a smooth stop, never a NaN command") {
  const auto chain = avt::test::Kr6Chain();
  struct Fault {
    const char* name;
    std::function<void(double, avt::control::ControllerInput*)> corrupt;
    avt::control::HoldReason reason;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const Fault faults[] = {
      {"NaN distance", [&](double t, auto* in) { if (t >= 1.0) in->d = nan; }, avt::control::HoldReason::kVisionNotFinite},
      {"NaN normal", [&](double t, auto* in) { if (t >= 1.0) in->n.x() = nan; }, avt::control::HoldReason::kVisionNotFinite},
      {"vision lost", [&](double t, auto* in) { if (t >= 1.0) in->vision_valid = false; }, avt::control::HoldReason::kVisionInvalid},
      {"vision stale", [&](double t, auto* in) { if (t >= 1.0) in->vision_stamp_s = 1.0 - 0.2; }, avt::control::HoldReason::kVisionStale},
      {"NaN reference", [&](double t, auto* in) { if (t >= 1.0) in->p_ref.z() = nan; }, avt::control::HoldReason::kReferenceNotFinite},
      {"reference stale", [&](double t, auto* in) { if (t >= 1.0) in->reference_stamp_s = 0.5; }, avt::control::HoldReason::kReferenceStale},
      {"NaN robot state", [&](double t, auto* in) { if (t >= 1.0) in->q_dot[2] = nan; }, avt::control::HoldReason::kRobotStateNotFinite},
      {"robot state stale", [&](double t, auto* in) { if (t >= 1.0) in->robot_stamp_s = 0.2; }, avt::control::HoldReason::kRobotStateStale},
  };
  for (const auto& fault : faults) {
    INFO(fault.name);
    DoorSim sim(chain, ControllerParams{});
    sim.StartAbove(0.0, 0.0, 0.10);
    const Eigen::Vector3d start = sim.tool();
    sim.corrupt = fault.corrupt;
    // moving at 0.1 m/s when the fault comes
    sim.Run(2.5, [&](double t) { return Eigen::Vector3d(start + Eigen::Vector3d(0.1 * t, 0, 0)); });
    bool finite = true, monotonic = true;
    double previous_speed = 1e9, stopped_at = -1;
    for (const auto& s : sim.samples) {
      finite = finite && s.q.allFinite() && s.q_dot.allFinite() && s.q_ddot.allFinite();
      if (s.t > 1.0 + 0.011) {
        CHECK(s.holding);
        const double speed = s.q_dot.cwiseAbs().maxCoeff();
        monotonic = monotonic && speed <= previous_speed + 1e-12;
        previous_speed = speed;
        if (speed < 1e-9 && stopped_at < 0) stopped_at = s.t;
      }
    }
    CHECK(finite);
    CHECK(monotonic);
    CHECK(stopped_at > 0.0);
    CHECK(stopped_at < 1.5);  // from ~0.1 m/s joint speeds at >= 10 rad/s^2: well under 0.5 s
    CHECK(sim.last.hold_reason == fault.reason);
  }
}

TEST_CASE("a seven-joint arm: the redundancy goes to the null space, the task is met") {
  const auto arm = avt::kinematics::Chain::FromUrdfFile(avt::test::TestDataDir() / "kinematics/data/seven_dof.urdf",
                                                        "world", "tool", 7);
  avt::control::TaskPriorityController controller(arm, ControllerParams{});
  JointVector q(7);
  q << 0.2, 0.5, 0.1, 1.2, -0.3, 1.4, 0.2;
  JointVector q_dot = JointVector::Zero(7);
  controller.Reset(q, q_dot);
  const auto X0 = arm.ForwardKinematics(q);
  const Eigen::Vector3d p_ref = X0.translation() + Eigen::Vector3d(0.03, -0.04, 0.02);
  const Eigen::Vector3d n = (X0.linear().col(2) + Eigen::Vector3d(0.05, 0.05, 0)).normalized();
  avt::control::ControllerOutput out;
  for (int k = 0; k < 1500; ++k) {
    avt::control::ControllerInput in;
    in.time_s = in.robot_stamp_s = in.vision_stamp_s = in.reference_stamp_s = k * 0.01;
    in.q = q;
    in.q_dot = q_dot;
    in.p_ref = p_ref;
    in.reference_valid = in.vision_valid = true;
    in.d = 0.5;
    in.n = n;
    REQUIRE(controller.Step(in, &out));
    CHECK(arm.WithinPositionLimits(out.q_c, 1e-9));
    q = out.q_c;
    q_dot = out.q_dot_c;
  }
  const auto X = arm.ForwardKinematics(q);
  CHECK((X.translation() - p_ref).norm() < 1e-4);
  CHECK(X.linear().col(2).dot(n) > std::cos(0.01 * M_PI / 180));
  CHECK(q_dot.norm() < 1e-3);  // the null-space motion is damped out
}
