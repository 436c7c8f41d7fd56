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

namespace {

// Eqs. (5)-(6) with the damped pseudoinverse of fix (e), written densely: an SVD of every A_i N_i,
// each singular value s kept as 1 / s at or above eps, and below it damped with lambda^2 =
// lambda_max^2 (1 - (s / eps)^2) or, with lambda_max = 0 (paper_exact), dropped.
Eigen::MatrixXd DampedPinv(const Eigen::MatrixXd& A, double eps, double lambda_max) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::MatrixXd pinv = Eigen::MatrixXd::Zero(A.cols(), A.rows());
  for (int i = 0; i < svd.singularValues().size(); ++i) {
    const double s = svd.singularValues()[i];
    double lambda2 = 0.0;
    if (s < eps) {
      if (lambda_max <= 0.0) continue;
      lambda2 = lambda_max * lambda_max * (1.0 - s * s / (eps * eps));
    }
    pinv += svd.matrixV().col(i) * (s / (s * s + lambda2)) * svd.matrixU().col(i).transpose();
  }
  return pinv;
}

struct DenseStack {
  Eigen::VectorXd x;
  Eigen::MatrixXd P;
  double eps, lambda;
  DenseStack(int n, double eps_in, double lambda_in)
      : x(Eigen::VectorXd::Zero(n)), P(Eigen::MatrixXd::Identity(n, n)), eps(eps_in), lambda(lambda_in) {}
  void Level(const Eigen::MatrixXd& A, const Eigen::VectorXd& b) {
    const Eigen::MatrixXd AP = A * P;
    const Eigen::MatrixXd pinv = DampedPinv(AP, eps, lambda);
    x += pinv * (b - A * x);
    P -= P * pinv * AP;
  }
};

// The stack of one period recomputed from the terms the controller reports, the levels in Table 1's
// order and, in the robust mode, the yaw level and the null-space damping below them.
void CheckStackAgainstDense(const TaskPriorityController& controller, const ControllerInput& in,
                            const ControllerOutput& out, double* worst) {
  const auto& p = controller.params();
  const bool robust = p.mode == Mode::kRobust;
  const auto& t = out.terms;
  const int n = static_cast<int>(in.q.size());
  DenseStack stack(n, p.pinv_epsilon, robust ? p.pinv_damping : 0.0);
  stack.Level(t.A1, t.b1);
  const Eigen::VectorXd x1 = stack.x;
  stack.Level(t.A2, Eigen::VectorXd::Constant(1, t.b2));  // A2 = 0 when Level 2 is inactive
  const Eigen::VectorXd x2 = stack.x;
  stack.Level(t.A3, t.b3);
  const Eigen::VectorXd x3 = stack.x;
  if (robust) {
    stack.Level(t.A4, Eigen::VectorXd::Constant(1, t.b4));  // A4 = 0 without hold_yaw
    Eigen::VectorXd b = -p.null_space_damping * in.q_dot;
    if (n > 6) {
      // towards mid-range; a joint without limits (continuous) towards 0
      const JointVector lo = controller.chain().lower_limits(), hi = controller.chain().upper_limits();
      for (int i = 0; i < n; ++i) {
        const double mid = std::isfinite(lo[i]) ? 0.5 * (lo[i] + hi[i]) : 0.0;
        b[i] += p.null_space_centering * (mid - in.q[i]);
      }
    }
    stack.x += stack.P * (b - stack.x);
  }
  const double scale = 1.0 + stack.x.norm();
  for (const double difference : {(out.x_level[0] - x1).norm(), (out.x_level[1] - x2).norm(),
                                  (out.x_level[2] - x3).norm(), (out.q_ddot_c - stack.x).norm()}) {
    // a NaN counts as the worst difference (std::max would pass it over)
    *worst = std::isfinite(difference) ? std::max(*worst, difference / scale) : INFINITY;
  }
}

}  // namespace

TEST_CASE("both modes, 6 and 7 joints, near singularities: the stack is the damped recursion of Eqs. (5)-(6)") {
  const auto kr6 = avt::test::Kr6Chain();
  const auto arm7 = avt::kinematics::Chain::FromUrdfFile(
      avt::test::TestDataDir() / "kinematics/data/seven_dof.urdf", "world", "tool", 7);
  std::mt19937 rng(avt::test::Seed());
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> distance(0.0005, 0.03);
  for (const Mode mode : {Mode::kRobust, Mode::kPaperExact}) {
    for (const auto* chain : {&kr6, &arm7}) {
      // the KR6 at its working pose and with its wrist stretched (q5 = 0: the singular wrist,
      // where the damping acts); the 7-joint arm at a bent pose
      const int n = chain->num_joints();
      std::vector<JointVector> poses;
      if (n == 6) {
        poses.push_back(Home());
        JointVector wrist = Home();
        wrist[4] = 0.0;
        poses.push_back(wrist);
      } else {
        JointVector q(7);
        q << 0.2, 0.5, 0.1, 1.2, -0.3, 1.4, 0.2;
        poses.push_back(q);
      }
      for (const JointVector& pose : poses) {
        CAPTURE(n);
        CAPTURE(static_cast<int>(mode));
        CAPTURE(pose.transpose());
        ControllerParams params;
        params.mode = mode;
        params.enforce_limits = false;  // the limits layer rescales x; this compares the stack alone
        TaskPriorityController controller(*chain, params);
        controller.Reset(pose, JointVector::Zero(n));
        double worst = 0.0;
        int active = 0, steps = 0;
        for (int k = 0; k < 400; ++k) {
          JointVector q = pose, q_dot(n);
          for (int i = 0; i < n; ++i) {
            q[i] += 0.03 * g(rng);
            q_dot[i] = 0.1 * g(rng);
          }
          const auto X = chain->ForwardKinematics(q);
          const Eigen::Vector3d p_ref = X.translation() + 0.01 * Eigen::Vector3d(g(rng), g(rng), g(rng));
          const Eigen::Vector3d normal = X.linear().col(2) + 0.05 * Eigen::Vector3d(g(rng), g(rng), g(rng));
          ControllerInput in = Input(q, q_dot, p_ref, distance(rng), normal, 0.01 * k);
          ControllerOutput out;
          if (!controller.Step(in, &out)) continue;  // a pitch singularity: the hold is tested elsewhere
          ++steps;
          active += out.terms.approach_active ? 1 : 0;
          CheckStackAgainstDense(controller, in, out, &worst);
        }
        CHECK(steps > 300);
        CHECK(active > 50);           // Level 2 active in part of the periods ...
        CHECK(active < steps - 50);   // ... and inactive in part
        CHECK(worst < 1e-9);
        MESSAGE("mode ", static_cast<int>(mode), ", ", n, " joints: worst relative difference ", worst, ", Level 2 active in ",
                active, " of ", steps);
      }
    }
  }
}
