// Both Jacobians and the bias term of Eq. (3) against central finite differences, on three robots.
#include <doctest/doctest.h>

#include <vector>

#include "avt/kinematics/rpy.h"
#include "kinematics_fixtures.h"

using avt::kinematics::Chain;
using avt::kinematics::Jacobian;
using avt::kinematics::JointVector;
using avt::kinematics::KinematicState;
using avt::kinematics::Status;
using avt::kinematics::Vector6;

namespace {

// Central differences with h = 1e-6 have truncation error ~h^2 * |f'''| ~ 1e-12 and round-off
// ~eps / h ~ 1e-10, both far below the 1e-6 the issue asks for.
constexpr double kStep = 1e-6;
constexpr double kTolerance = 1e-6;

Eigen::Vector3d AngularDifference(const Eigen::Matrix3d& R_plus, const Eigen::Matrix3d& R_minus) {
  const Eigen::AngleAxisd aa(R_plus * R_minus.transpose());
  return aa.axis() * aa.angle();
}

Eigen::Vector3d WrappedDifference(Eigen::Vector3d a, const Eigen::Vector3d& b) {
  for (int i = 0; i < 3; ++i) a[i] = std::remainder(a[i] - b[i], 2 * M_PI);
  return a;
}

Jacobian NumericGeometric(const Chain& chain, const JointVector& q) {
  Jacobian J(6, chain.num_joints());
  for (int i = 0; i < chain.num_joints(); ++i) {
    JointVector qp = q, qm = q;
    qp[i] += kStep;
    qm[i] -= kStep;
    const auto Xp = chain.ForwardKinematics(qp), Xm = chain.ForwardKinematics(qm);
    J.col(i) << (Xp.translation() - Xm.translation()) / (2 * kStep),
        AngularDifference(Xp.linear(), Xm.linear()) / (2 * kStep);
  }
  return J;
}

Jacobian NumericAnalytic(const Chain& chain, const JointVector& q) {
  Jacobian J(6, chain.num_joints());
  for (int i = 0; i < chain.num_joints(); ++i) {
    JointVector qp = q, qm = q;
    qp[i] += kStep;
    qm[i] -= kStep;
    const Vector6 pp = avt::kinematics::PoseVector(chain.ForwardKinematics(qp));
    const Vector6 pm = avt::kinematics::PoseVector(chain.ForwardKinematics(qm));
    J.col(i) << (pp.head<3>() - pm.head<3>()) / (2 * kStep),
        WrappedDifference(pp.tail<3>(), pm.tail<3>()) / (2 * kStep);
  }
  return J;
}

void CheckChain(const Chain& chain, int trials) {
  std::mt19937 rng(avt::test::Seed());
  int checked = 0;
  for (int trial = 0; trial < trials; ++trial) {
    const JointVector q = avt::test::RandomConfiguration(chain, rng);
    JointVector q_dot(chain.num_joints());
    for (int i = 0; i < chain.num_joints(); ++i) q_dot[i] = std::uniform_real_distribution<double>(-1, 1)(rng);

    KinematicState s;
    const Status status = chain.Evaluate(q, q_dot, &s);
    // the geometric parts are filled even at the rpy singularity
    CHECK((s.J_geometric - NumericGeometric(chain, q)).cwiseAbs().maxCoeff() < kTolerance);
    CHECK((s.X_BT.matrix() - chain.ForwardKinematics(q).matrix()).cwiseAbs().maxCoeff() < 1e-15);
    if (status == Status::kRepresentationSingular) continue;
    REQUIRE(status == Status::kOk);
    if (std::abs(std::cos(s.p[4])) < 0.1) continue;  // too close to pitch = 90 deg for FD
    ++checked;
    CHECK((s.J - NumericAnalytic(chain, q)).cwiseAbs().maxCoeff() < kTolerance);
    CHECK((s.p_dot - s.J * q_dot).norm() < 1e-12);
    // without the bias: the same pose, Jacobians and p_dot, bit for bit, and J_dot q_dot zero
    {
      KinematicState no_bias;
      no_bias.J_dot_q_dot.setConstant(1.0);
      REQUIRE(chain.Evaluate(q, q_dot, &no_bias, Chain::kMinCosPitch, Chain::Bias::kSkip) == Status::kOk);
      CHECK(no_bias.p == s.p);
      CHECK(no_bias.J == s.J);
      CHECK(no_bias.J_geometric == s.J_geometric);
      CHECK(no_bias.p_dot == s.p_dot);
      CHECK(no_bias.J_dot_q_dot.isZero(0.0));
    }

    // Eq. (3): J_dot q_dot = d/dt (J(q + t q_dot) q_dot) at t = 0
    KinematicState plus, minus;
    JointVector qp = q + kStep * q_dot, qm = q - kStep * q_dot;
    REQUIRE(chain.Evaluate(qp, q_dot, &plus) == Status::kOk);
    REQUIRE(chain.Evaluate(qm, q_dot, &minus) == Status::kOk);
    const Vector6 numeric_bias = (plus.p_dot - minus.p_dot) / (2 * kStep);
    CHECK((s.J_dot_q_dot - numeric_bias).cwiseAbs().maxCoeff() < kTolerance);

    Vector6 geometric_bias;
    REQUIRE(chain.GeometricBias(q, q_dot, &geometric_bias) == Status::kOk);
    Jacobian Jp, Jm;
    Eigen::Isometry3d X;
    chain.GeometricJacobian(qp, &X, &Jp);
    chain.GeometricJacobian(qm, &X, &Jm);
    CHECK((geometric_bias - (Jp - Jm) * q_dot / (2 * kStep)).cwiseAbs().maxCoeff() < kTolerance);
  }
  CHECK(checked > trials / 2);  // the analytic checks really ran
}

}  // namespace

TEST_CASE("KR6: Jacobians and bias against finite differences") { CheckChain(avt::test::Kr6(), 200); }

TEST_CASE("seven-joint arm: Jacobians and bias against finite differences") {
  CheckChain(avt::test::SevenDof(), 200);
}

TEST_CASE("gantry with prismatic joints: Jacobians and bias against finite differences") {
  CheckChain(avt::test::Gantry(), 100);
}

TEST_CASE("bad inputs to the real-time functions return codes, never crash") {
  const auto kr6 = avt::test::Kr6();
  KinematicState s;
  JointVector q = JointVector::Zero(6), q_dot = JointVector::Zero(6);
  CHECK(kr6.Evaluate(JointVector::Zero(5), q_dot, &s) == Status::kWrongSize);
  q[2] = std::numeric_limits<double>::quiet_NaN();
  CHECK(kr6.Evaluate(q, q_dot, &s) == Status::kNotFinite);
  q[2] = 0;
  q_dot[0] = std::numeric_limits<double>::infinity();
  CHECK(kr6.Evaluate(q, q_dot, &s) == Status::kNotFinite);
  // q = 0 points the tool along +x: pitch = 90 deg, where Eq. (2) has no analytic Jacobian
  q_dot.setZero();
  CHECK(kr6.Evaluate(q, q_dot, &s) == Status::kRepresentationSingular);
}

TEST_CASE("the per-cycle functions allocate nothing") {
  {
    // the counter itself works: it must see this allocation
    avt::test::AllocationCounter counter;
    std::vector<double> v(100, 1.0);
    CHECK(v.back() == 1.0);
    CHECK(counter.count() == 1);
  }
  for (const Chain& chain : {avt::test::Kr6(), avt::test::SevenDof()}) {
    std::mt19937 rng(avt::test::Seed());
    const JointVector q = avt::test::RandomConfiguration(chain, rng);
    const JointVector q_dot = JointVector::Constant(chain.num_joints(), 0.3);
    KinematicState s;
    Vector6 bias;
    Eigen::Isometry3d X;
    Jacobian J;
    avt::test::AllocationCounter counter;
    for (int i = 0; i < 100; ++i) {
      X = chain.ForwardKinematics(q);
      chain.GeometricJacobian(q, &X, &J);
      chain.GeometricBias(q, q_dot, &bias);
      chain.Evaluate(q, q_dot, &s);
    }
    CHECK(counter.count() == 0);
  }
}
