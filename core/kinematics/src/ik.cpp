#include "avt/kinematics/ik.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace avt::kinematics {

namespace {

using Task = Eigen::Matrix<double, 5, Eigen::Dynamic, Eigen::ColMajor, 5, kMaxJoints>;

// Position error and the two tilt components (about T's x and y axes) that turn z_T onto `a`.
Eigen::Matrix<double, 5, 1> TaskError(const Eigen::Isometry3d& X_BT, const ToolPlacement& target,
                                      double* position_error, double* angle_error) {
  const Eigen::Vector3d e_p = target.position_B - X_BT.translation();
  const Eigen::Vector3d z = X_BT.linear().col(2);
  const Eigen::Vector3d a = target.approach_B.normalized();
  const Eigen::Vector3d axis = z.cross(a);
  const double angle = std::atan2(axis.norm(), z.dot(a));
  const Eigen::Vector3d rot = axis.norm() > 1e-12 ? Eigen::Vector3d(axis.normalized() * angle)
                                                  : Eigen::Vector3d::Zero();
  *position_error = e_p.norm();
  *angle_error = angle;
  Eigen::Matrix<double, 5, 1> e;
  e << e_p, X_BT.linear().col(0).dot(rot), X_BT.linear().col(1).dot(rot);
  return e;
}

}  // namespace

IkResult SolveToolPlacement(const Chain& chain, const JointVector& q_seed,
                            const ToolPlacement& target, const IkOptions& options) {
  const int n = chain.num_joints();
  IkResult result;
  result.q = q_seed;
  const JointVector lower = chain.lower_limits();
  const JointVector upper = chain.upper_limits();
  for (int i = 0; i < n; ++i) result.q[i] = std::clamp(result.q[i], lower[i], upper[i]);

  Eigen::Isometry3d X_BT;
  Jacobian J;
  Task A(5, n);
  for (int it = 0; it <= options.max_iterations; ++it) {
    if (chain.GeometricJacobian(result.q, &X_BT, &J) != Status::kOk) return result;
    const auto e = TaskError(X_BT, target, &result.position_error, &result.angle_error);
    result.iterations = it;
    if (result.position_error < options.position_tolerance &&
        result.angle_error < options.angle_tolerance) {
      result.converged = true;
      return result;
    }
    if (it == options.max_iterations) break;

    A.topRows<3>() = J.topRows<3>();
    A.row(3) = X_BT.linear().col(0).transpose() * J.bottomRows<3>();
    A.row(4) = X_BT.linear().col(1).transpose() * J.bottomRows<3>();

    // dq = A^T (A A^T + lambda^2 I)^-1 e, plus a null-space pull towards the seed. A joint held
    // at its limit that the step would push further out is taken out of the task and the step
    // solved again, so that the other joints do the work instead of the solver stalling.
    JointVector dq(n);
    for (int pass = 0; pass < 2; ++pass) {
      const Eigen::Matrix<double, 5, 5> AAt =
          A * A.transpose() +
          options.damping * options.damping * Eigen::Matrix<double, 5, 5>::Identity();
      const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> ldlt(AAt);
      dq = A.transpose() * ldlt.solve(e);
      JointVector pull = options.null_space_gain * (q_seed - result.q);
      for (int i = 0; i < n; ++i) {
        if (A.col(i).isZero()) pull[i] = 0.0;
      }
      // the pull goes through an (almost) undamped projector: a damped one leaks into the task
      // and leaves a steady error
      const Eigen::LDLT<Eigen::Matrix<double, 5, 5>> exact(
          A * A.transpose() + 1e-12 * Eigen::Matrix<double, 5, 5>::Identity());
      dq += pull - A.transpose() * exact.solve(A * pull);
      bool blocked = false;
      for (int i = 0; i < n; ++i) {
        const bool at_lower = result.q[i] <= lower[i] && dq[i] < 0.0;
        const bool at_upper = result.q[i] >= upper[i] && dq[i] > 0.0;
        if ((at_lower || at_upper) && !A.col(i).isZero()) {
          A.col(i).setZero();
          blocked = true;
        }
      }
      if (!blocked) break;
    }
    for (int i = 0; i < n; ++i) {
      if (A.col(i).isZero()) dq[i] = 0.0;
    }

    const double largest = dq.cwiseAbs().maxCoeff();
    if (largest > options.max_step) dq *= options.max_step / largest;
    for (int i = 0; i < n; ++i) result.q[i] = std::clamp(result.q[i] + dq[i], lower[i], upper[i]);
  }
  return result;
}

IkResult SolveToolPlacementFromSeeds(const Chain& chain, std::span<const JointVector> seeds,
                                     const ToolPlacement& target, const IkOptions& options) {
  IkResult best;
  best.position_error = std::numeric_limits<double>::infinity();
  for (const JointVector& seed : seeds) {
    IkResult r = SolveToolPlacement(chain, seed, target, options);
    if (r.converged) return r;
    if (r.position_error + r.angle_error < best.position_error + best.angle_error) best = r;
  }
  return best;
}

std::vector<JointVector> SpreadSeeds(const Chain& chain, int count) {
  // Halton sequence, one prime base per joint
  static constexpr int kPrimes[kMaxJoints] = {2, 3, 5, 7, 11, 13, 17};
  std::vector<JointVector> seeds;
  for (int k = 1; k <= count; ++k) {
    JointVector q(chain.num_joints());
    for (int i = 0; i < chain.num_joints(); ++i) {
      double f = 1.0, r = 0.0;
      for (int index = k; index > 0; index /= kPrimes[i]) {
        f /= kPrimes[i];
        r += f * (index % kPrimes[i]);
      }
      const Joint& j = chain.joint(i);
      const double lo = std::isfinite(j.lower) ? j.lower : -std::numbers::pi;
      const double hi = std::isfinite(j.upper) ? j.upper : std::numbers::pi;
      q[i] = lo + r * (hi - lo);
    }
    seeds.push_back(q);
  }
  return seeds;
}

}  // namespace avt::kinematics
