// Each level against its equation, and the task-priority solution against Eqs. (5)-(6).
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "avt/control/task_priority_controller.h"
#include "avt/kinematics/rpy.h"
#include "door_sim.h"

using avt::control::ControllerInput;
using avt::control::ControllerOutput;
using avt::control::ControllerParams;
using avt::control::Mode;
using avt::control::TaskPriorityController;
using avt::kinematics::JointVector;

namespace {

JointVector Home() {
  JointVector q(6);
  q << 0.1, -1.4, 1.5, 0.2, 1.3, -0.3;
  return q;
}

ControllerInput Input(const JointVector& q, const JointVector& q_dot, const Eigen::Vector3d& p_ref, double d,
                      const Eigen::Vector3d& n, double t) {
  ControllerInput in;
  in.time_s = in.robot_stamp_s = in.vision_stamp_s = in.reference_stamp_s = t;
  in.q = q;
  in.q_dot = q_dot;
  in.p_ref = p_ref;
  in.reference_valid = true;
  in.d = d;
  in.n = n.normalized();
  in.vision_valid = true;
  return in;
}

}  // namespace

TEST_CASE("LC2: the orientation of n puts the tool z-axis along n, pitch within +-90 deg") {
  std::mt19937 rng(avt::test::Seed());
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> yaw(-3.1, 3.1);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double y = yaw(rng);
    const Eigen::Vector2d o = TaskPriorityController::OrientationOfVector(n, y);
    const Eigen::Matrix3d R = avt::kinematics::RotationFromRpy({o.x(), o.y(), y});
    CHECK((R.col(2) - n).norm() < 1e-9);
    CHECK(std::cos(o.y()) >= 0.0);
  }
  // the tool pointing straight down: roll pi, pitch 0
  const auto down = TaskPriorityController::OrientationOfVector({0, 0, -1}, 0.3);
  CHECK(std::abs(std::abs(down.x()) - M_PI) < 1e-12);
  CHECK(std::abs(down.y()) < 1e-12);
}

TEST_CASE("paper_exact: A_i and b_i are Eqs. (11), (15), (17) and the solution follows Eqs. (5)-(6)") {
  const auto chain = avt::test::Kr6Chain();
  ControllerParams params;
  params.mode = Mode::kPaperExact;
  params.enforce_limits = false;
  TaskPriorityController controller(chain, params);
  const JointVector q = Home();
  JointVector q_dot(6);
  q_dot << 0.05, -0.02, 0.03, 0.01, -0.04, 0.02;
  controller.Reset(q, q_dot);

  avt::kinematics::KinematicState k;
  REQUIRE(chain.Evaluate(q, q_dot, &k) == avt::kinematics::Status::kOk);
  // n tilted from the tool axis, the surface 1 mm closer than eps_d: the constraint is active
  const Eigen::Vector3d n = (k.X_BT.linear().col(2) + Eigen::Vector3d(0.1, -0.05, 0.0)).normalized();
  const Eigen::Vector3d p_ref = k.p.head<3>() + Eigen::Vector3d(0.01, -0.02, -0.03);
  const double d = 0.001;
  ControllerOutput out;
  REQUIRE(controller.Step(Input(q, q_dot, p_ref, d, n, 0.0), &out));
  const auto& t = out.terms;

  // first period: the finite differences have no history, so the reference derivatives are zero
  const Eigen::Vector2d o_ref = TaskPriorityController::OrientationOfVector(n, k.p[5]);
  Eigen::Vector2d e_o(std::remainder(o_ref.x() - k.p[3], 2 * M_PI), o_ref.y() - k.p[4]);
  const Eigen::Vector2d e_o_dot = -k.p_dot.segment<2>(3);
  auto sign = [](double v) { return v > 0 ? 1.0 : (v < 0 ? -1.0 : 0.0); };
  Eigen::Vector2d b1 = params.Kd1 * e_o_dot + params.Kp1 * e_o;
  for (int i = 0; i < 2; ++i) b1[i] += sign(e_o_dot[i] + params.Kp1 / params.Kd1 * e_o[i]) * params.u1;
  CHECK((t.A1 - k.J.middleRows<2>(3)).norm() < 1e-12);
  CHECK((t.b1 - b1).norm() < 1e-9);

  const double phi = params.eps_d - d + params.K2 * n.dot(k.J.topRows<3>() * q_dot);
  CHECK(t.phi_d == doctest::Approx(phi).epsilon(1e-12));
  REQUIRE(t.approach_active);
  CHECK((t.A2 - params.K2 * n.transpose() * k.J.topRows<3>()).norm() < 1e-12);
  CHECK(t.b2 == doctest::Approx(-params.u2));

  const Eigen::Vector3d e_p = p_ref - k.p.head<3>();
  const Eigen::Vector3d e_p_dot = -k.p_dot.head<3>();
  Eigen::Vector3d b3 = params.Kd3 * e_p_dot + params.Kp3 * e_p;
  for (int i = 0; i < 3; ++i) b3[i] += sign(e_p_dot[i] + params.Kp3 / params.Kd3 * e_p[i]) * params.u3;
  CHECK((t.A3 - k.J.topRows<3>()).norm() < 1e-12);
  CHECK((t.b3 - b3).norm() < 1e-9);

  // Eqs. (5)-(6) recomputed here with JacobiSVD pseudoinverses
  auto pinv = [](const Eigen::MatrixXd& A) {
    return Eigen::MatrixXd(A.completeOrthogonalDecomposition().pseudoInverse());
  };
  Eigen::MatrixXd A1 = t.A1, A2 = t.A2, A3 = t.A3;
  Eigen::VectorXd x1 = pinv(A1) * t.b1;
  Eigen::MatrixXd N1 = Eigen::MatrixXd::Identity(6, 6) - pinv(A1) * A1;
  Eigen::VectorXd x2 = x1 + pinv(A2 * N1) * (Eigen::VectorXd::Constant(1, t.b2) - A2 * x1);
  Eigen::MatrixXd N2 = N1 * (Eigen::MatrixXd::Identity(6, 6) - pinv(A2 * N1) * (A2 * N1));
  Eigen::VectorXd x3 = x2 + pinv(A3 * N2) * (t.b3 - A3 * x2);
  CHECK((out.x_level[0] - x1).norm() < 1e-9);
  CHECK((out.x_level[1] - x2).norm() < 1e-9);
  CHECK((out.x_level[2] - x3).norm() < 1e-9);
  // priorities: level 1 and level 2 hold exactly, level 3 takes what is left
  CHECK((t.A1 * out.x_level[2] - t.b1).norm() < 1e-9);
  CHECK(std::abs((t.A2 * out.x_level[2])(0) - t.b2) < 1e-9);
  // LC25-LC26: the double integration
  CHECK((out.q_dot_c - (q_dot + out.q_ddot_c * params.Ts)).norm() < 1e-12);
  CHECK((out.q_c - (q + out.q_dot_c * params.Ts)).norm() < 1e-12);
}

TEST_CASE("each level alone: with the others satisfied it drives its own error") {
  const auto chain = avt::test::Kr6Chain();
  ControllerParams params;
  params.mode = Mode::kPaperExact;
  TaskPriorityController controller(chain, params);
  const JointVector q = Home(), q_dot = JointVector::Zero(6);
  avt::kinematics::KinematicState k;
  chain.Evaluate(q, q_dot, &k);
  const Eigen::Vector3d z = k.X_BT.linear().col(2);

  SUBCASE("level 3: a reference 1 cm away, orientation already right, surface far") {
    controller.Reset(q, q_dot);
    ControllerOutput out;
    const Eigen::Vector3d offset(0.01, 0, 0);
    controller.Step(Input(q, q_dot, k.p.head<3>() + offset, 0.5, z, 0.0), &out);
    CHECK(out.terms.e_o.norm() < 1e-9);
    CHECK_FALSE(out.terms.approach_active);
    // the tool accelerates towards the reference: Kp3 e_p + u3 along x
    const Eigen::Vector3d a = k.J.topRows<3>() * out.q_ddot_c;
    CHECK(a.x() == doctest::Approx(params.Kp3 * 0.01 + params.u3).epsilon(1e-6));
    CHECK(std::abs(a.y()) < 1e-9);
  }
  SUBCASE("level 1: n tilted 5 deg, reference at the tool") {
    controller.Reset(q, q_dot);
    ControllerOutput out;
    const Eigen::Vector3d n = Eigen::AngleAxisd(5 * M_PI / 180, k.X_BT.linear().col(0)) * z;
    controller.Step(Input(q, q_dot, k.p.head<3>(), 0.5, n, 0.0), &out);
    CHECK(out.terms.e_o.norm() == doctest::Approx(5 * M_PI / 180).epsilon(0.05));
    const Eigen::Vector2d o_ddot = k.J.middleRows<2>(3) * out.q_ddot_c;
    CHECK((o_ddot - out.terms.b1).norm() < 1e-9);
  }
  SUBCASE("level 2: the surface closer than eps_d, the operator pushing in: the tool accelerates away") {
    controller.Reset(q, q_dot);
    ControllerOutput out;
    controller.Step(Input(q, q_dot, k.p.head<3>() + 0.02 * z, 0.001, z, 0.0), &out);
    REQUIRE(out.terms.approach_active);
    const double along_n = z.dot(k.J.topRows<3>() * out.q_ddot_c);
    CHECK(along_n == doctest::Approx(-params.u2 / params.K2).epsilon(1e-6));
  }
}
