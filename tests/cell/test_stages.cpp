// The pipeline's stages on their own: the kinematic snapshot, the wrench compensation, the fault
// injector, the in-process link.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

#include "avt/cell/fault_injector.h"
#include "avt/cell/kinematic_stage.h"
#include "avt/cell/link.h"
#include "avt/cell/wrench_compensation.h"
#include "avt/kinematics/rpy.h"
#include "test_support.h"

namespace {

avt::kinematics::Chain Kr6(const char* tip = "polisher_tcp") {
  return avt::kinematics::Chain::FromUrdfFile(avt::test::SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf",
                                               "base_link", tip);
}

avt_joint_state_t State(double stamp, const Eigen::Matrix<double, 6, 1>& q, const Eigen::Matrix<double, 6, 1>& q_dot) {
  avt_joint_state_t s{};
  s.struct_size = sizeof s;
  s.joint_count = 6;
  s.stamp_s = stamp;
  for (int i = 0; i < 6; ++i) {
    s.q[i] = q[i];
    s.q_dot[i] = q_dot[i];
  }
  s.flags = AVT_ROBOT_STATE_VALID;
  return s;
}

}  // namespace

TEST_CASE("kinematic stage: one snapshot per new state, the tool's velocity J q_dot, the sensor's pose") {
  const auto chain = Kr6();
  const auto sensor = Kr6("tool0");
  avt::cell::KinematicStage stage(chain, &sensor);
  std::mt19937 rng(avt::test::Seed());
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  Eigen::Matrix<double, 6, 1> q, q_dot;
  q << 0.1, -1.4, 1.5, 0.2, 1.3, -0.3;
  for (int i = 0; i < 6; ++i) q_dot[i] = u(rng);
  REQUIRE(stage.Update(State(0.0, q, q_dot)));
  const auto& s = stage.snapshot();
  avt::kinematics::JointVector qv = q;
  CHECK((s.X_BT.matrix() - chain.ForwardKinematics(qv).matrix()).norm() < 1e-12);
  CHECK((s.X_BS.matrix() - sensor.ForwardKinematics(qv).matrix()).norm() < 1e-12);
  // J q_dot against the tool's motion over a small step (central difference)
  const double h = 1e-6;
  const avt::kinematics::JointVector qp = q + h * q_dot, qm = q - h * q_dot;
  const Eigen::Vector3d v_fd =
      (chain.ForwardKinematics(qp).translation() - chain.ForwardKinematics(qm).translation()) / (2.0 * h);
  CHECK((s.tool_v - v_fd).norm() < 1e-7);
  CHECK(s.tool_a.isZero());  // one state: no acceleration yet
  // the same stamp is the same state: nothing moves
  Eigen::Matrix<double, 6, 1> other = q;
  other[0] += 0.3;
  CHECK_FALSE(stage.Update(State(0.0, other, q_dot)));
  CHECK((s.X_BT.matrix() - chain.ForwardKinematics(qv).matrix()).norm() < 1e-12);
  // a constant joint acceleration: the tool's acceleration converges to d(J q_dot)/dt
  Eigen::Matrix<double, 6, 1> qdd = Eigen::Matrix<double, 6, 1>::Constant(0.2);
  double t = 0.0;
  for (int k = 1; k <= 500; ++k) {  // 1 s at 2 ms
    t = k * 0.002;
    REQUIRE(stage.Update(State(t, q + q_dot * t + 0.5 * qdd * t * t, q_dot + qdd * t)));
  }
  const double dt = 1e-4;
  auto velocity = [&](double at) {
    const avt::kinematics::JointVector qa = q + q_dot * at + 0.5 * qdd * at * at;
    avt::kinematics::Jacobian J;
    Eigen::Isometry3d X;
    chain.GeometricJacobian(qa, &X, &J);
    const avt::kinematics::JointVector qda = q_dot + qdd * at;
    return Eigen::Vector3d(J.topRows<3>() * qda);
  };
  const Eigen::Vector3d a_true = (velocity(t) - velocity(t - dt)) / dt;
  // a 10 Hz low-pass lags a changing acceleration: within 5 % of its size (and 1 cm/s^2)
  CHECK((s.tool_a - a_true).norm() < 0.05 * a_true.norm() + 0.01);
}

TEST_CASE("wrench compensation: weight, its torque about the sensor, and the bias leave the contact wrench") {
  avt::cell::WrenchCompensationParams p;
  p.mass = 1.2;
  p.com = {0.0, 0.0, 0.08};
  p.tare_time = 0.5;
  avt::cell::WrenchCompensation comp(p);
  const Eigen::Vector3d bias_f(0.7, -0.3, 1.1), bias_t(0.02, 0.05, -0.01);
  // what the sensor reads with the tool's own load, a bias, and an external force F at point r (S)
  auto read = [&](const Eigen::Matrix3d& R_BS, const Eigen::Vector3d& F_B, const Eigen::Vector3d& r_S,
                  Eigen::Vector3d* f_S, Eigen::Vector3d* t_S) {
    const Eigen::Vector3d w_S = R_BS.transpose() * (p.mass * Eigen::Vector3d(0, 0, -9.81));
    const Eigen::Vector3d F_S = R_BS.transpose() * F_B;
    *f_S = bias_f + w_S + F_S;
    *t_S = bias_t + p.com.cross(w_S) + r_S.cross(F_S);
  };
  const Eigen::Matrix3d R0 = avt::kinematics::RotationFromRpy({3.1, 0.1, 0.4});
  Eigen::Vector3d f, tq;
  for (double t = 0.0; t < 0.5; t += 0.01) {  // still, out of contact: the bias is estimated
    read(R0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &f, &tq);
    CHECK_FALSE(comp.Update(t, f, tq, R0));
  }
  read(R0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &f, &tq);
  CHECK_FALSE(comp.Update(0.5, f, tq, R0));  // the tare time: the bias is set from the samples so far
  CHECK(comp.tared());
  CHECK((comp.force_bias() - bias_f).norm() < 1e-12);
  CHECK((comp.torque_bias() - bias_t).norm() < 1e-12);
  // another orientation, a contact force at the pad (8 cm out): only the contact remains
  const Eigen::Matrix3d R1 = avt::kinematics::RotationFromRpy({2.5, -0.4, 1.2});
  const Eigen::Vector3d F_B(1.0, -2.0, 6.0), r_S(0.0, 0.0, 0.1);
  read(R1, F_B, r_S, &f, &tq);
  REQUIRE(comp.Update(1.0, f, tq, R1));
  CHECK((comp.output().force_B - F_B).norm() < 1e-9);
  CHECK((comp.output().torque_B - R1 * r_S.cross(R1.transpose() * F_B)).norm() < 1e-9);
  // without the centre of mass the weight's torque would be left in: 1.2 kg at 8 cm is ~0.9 N m
  avt::cell::WrenchCompensationParams no_com = p;
  no_com.com.setZero();
  avt::cell::WrenchCompensation naive(no_com);
  for (double t = 0.0; t <= 0.5; t += 0.01) {
    read(R0, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &f, &tq);
    naive.Update(t, f, tq, R0);
  }
  read(R1, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), &f, &tq);
  naive.Update(1.0, f, tq, R1);  // the tare, if the loop above stopped short of 0.5 s
  naive.Update(1.01, f, tq, R1);
  CHECK(naive.output().torque_B.norm() > 0.1);
}

TEST_CASE("fault injector: each fault changes its stream only while it lasts") {
  using Kind = avt::config::Fault::Kind;
  std::vector<avt::config::Fault> faults(4);
  faults[0].kind = Kind::kVisionNaN;
  faults[0].start = 1.0;
  faults[0].duration = 0.5;
  faults[1].kind = Kind::kForceSpike;
  faults[1].start = 2.0;
  faults[1].duration = 0.1;
  faults[1].force = {0.0, 0.0, 40.0};
  faults[2].kind = Kind::kOperatorLinkLost;
  faults[2].start = 3.0;
  faults[2].duration = 0.2;
  faults[3].kind = Kind::kVisionDropout;
  faults[3].start = 4.0;
  faults[3].duration = 0.2;
  avt::cell::FaultInjector injector(&faults);
  auto vision = [&](double t, bool* present, double* d) {
    injector.Begin(t);
    *present = true;
    *d = 0.01;
    Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
    injector.Vision(present, d, &n);
  };
  bool present;
  double d;
  vision(0.999, &present, &d);
  CHECK((present && d == 0.01));
  vision(1.0, &present, &d);
  CHECK((present && std::isnan(d)));
  vision(1.5, &present, &d);  // [start, start + duration)
  CHECK((present && d == 0.01));
  vision(4.1, &present, &d);
  CHECK_FALSE(present);
  injector.Begin(2.05);
  Eigen::Vector3d contact(1.0, 0.0, 0.0);
  injector.Contact(&contact);
  CHECK((contact - Eigen::Vector3d(1.0, 0.0, 40.0)).norm() < 1e-12);
  // the link loses what is sent while the fault lasts, and nothing else
  avt::cell::InProcessLink wire(0.0, 0.001);
  avt::cell::FaultyLink link(&wire, &injector);
  avt::cell::OperatorCommand sent, got;
  injector.Begin(3.1);
  sent.sequence = 1;
  link.SendCommand(3.1, sent);
  CHECK_FALSE(link.ReceiveCommand(3.1, &got));
  injector.Begin(3.2);
  sent.sequence = 2;
  link.SendCommand(3.2, sent);
  REQUIRE(link.ReceiveCommand(3.2, &got));
  CHECK(got.sequence == 2);
  // no faults: everything passes
  avt::cell::FaultInjector none;
  none.Begin(1.0);
  bool deadman = true, valid = true;
  none.Deadman(&deadman);
  none.Haptic(&valid);
  none.Wrench(&valid);
  CHECK((deadman && valid && !none.DropsCommands()));
}

TEST_CASE("in-process link: each way delayed, the newest arrival wins, fixed capacity") {
  avt::cell::InProcessLink link(0.030, 0.001);
  avt::cell::CellFeedback fb, got;
  for (int k = 0; k <= 100; ++k) {
    const double t = k * 0.001;
    fb.sequence = static_cast<uint64_t>(k);
    fb.stamp_s = t;
    link.SendFeedback(t, fb);
    const bool arrived = link.ReceiveFeedback(t, &got);
    if (t < 0.030 - 1e-9) {
      CHECK_FALSE(arrived);
    } else {
      REQUIRE(arrived);
      CHECK(got.stamp_s == doctest::Approx(t - 0.030));
    }
  }
  // several in flight at once: one Receive takes the newest that has arrived
  avt::cell::InProcessLink slow(0.010, 0.001);
  avt::cell::OperatorCommand c, out;
  for (int k = 0; k < 5; ++k) {
    c.sequence = static_cast<uint64_t>(k);
    slow.SendCommand(k * 0.001, c);
  }
  REQUIRE(slow.ReceiveCommand(0.0135, &out));
  CHECK(out.sequence == 3);
  CHECK_FALSE(slow.ReceiveCommand(0.0135, &out));
}
