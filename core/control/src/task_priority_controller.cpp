#include "avt/control/task_priority_controller.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <type_traits>

#include "avt/base/error.h"
#include "avt/base/trig.h"

namespace avt::control {

namespace {

using JointMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxJoints, kMaxJoints>;

// (-pi, pi]; the angles here are sums of two wrapped angles, so one or two steps do
double Wrap(double angle) {
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  if (angle > -std::numbers::pi && angle <= std::numbers::pi) return angle;
  if (std::abs(angle) > 4.0 * kTwoPi || !std::isfinite(angle)) return std::remainder(angle, kTwoPi);
  while (angle > std::numbers::pi) angle -= kTwoPi;
  while (angle <= -std::numbers::pi) angle += kTwoPi;
  return angle;
}
Eigen::Vector2d Wrap(const Eigen::Vector2d& v) { return {Wrap(v.x()), Wrap(v.y())}; }

double Sign(double v) { return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0); }
template <typename V>
V SignOf(const V& v) {
  return v.unaryExpr([](double x) { return Sign(x); });
}

// Weight 1 / (s^2 + lambda^2) for a squared singular value s2: singular values below eps are
// dropped when lambda_max = 0 (the paper's threshold) or damped with lambda^2 = lambda_max^2
// (1 - (s/eps)^2) (fix (e)).
double InverseWeight(double s2, double eps, double lambda_max) {
  s2 = std::max(0.0, s2);
  double lambda2 = 0.0;
  if (s2 < eps * eps) {
    if (lambda_max <= 0.0) return 0.0;
    lambda2 = lambda_max * lambda_max * (1.0 - s2 / (eps * eps));
  }
  return s2 + lambda2 > 1e-300 ? 1.0 / (s2 + lambda2) : 0.0;
}

// The inverse of a symmetric positive definite M x M matrix (M = 2, 3) in closed form, when each
// of its eigenvalues is at least `min_eigenvalue`; false (and nothing written) when that cannot
// be shown. The test is a lower bound on the smallest eigenvalue from the determinant and the
// trace: for 2 x 2, l_min = det / l_max >= det / tr; for 3 x 3, l_min = det / (l_2 l_3) >= det /
// (tr / 2)^2. Where it holds, InverseWeight gives 1 / l for every eigenvalue l, so this inverse is
// the weighted one the eigen decomposition would give, at a fraction of its cost.
template <int M>
bool InverseIfConditioned(const Eigen::Matrix<double, M, M>& G, double min_eigenvalue,
                          Eigen::Matrix<double, M, M>* inverse) {
  if constexpr (M == 2) {
    const double det = G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0);
    const double tr = G(0, 0) + G(1, 1);
    if (!(det >= min_eigenvalue * tr) || !(det > 0.0)) return false;
    const double inv = 1.0 / det;
    *inverse << G(1, 1) * inv, -G(0, 1) * inv, -G(1, 0) * inv, G(0, 0) * inv;
    return true;
  } else {
    static_assert(M == 3);
    const double c00 = G(1, 1) * G(2, 2) - G(1, 2) * G(2, 1);
    const double c01 = G(1, 2) * G(2, 0) - G(1, 0) * G(2, 2);
    const double c02 = G(1, 0) * G(2, 1) - G(1, 1) * G(2, 0);
    const double det = G(0, 0) * c00 + G(0, 1) * c01 + G(0, 2) * c02;
    const double tr = G(0, 0) + G(1, 1) + G(2, 2);
    if (!(4.0 * det >= min_eigenvalue * tr * tr) || !(det > 0.0)) return false;
    const double inv = 1.0 / det;
    const double c11 = G(0, 0) * G(2, 2) - G(0, 2) * G(2, 0);
    const double c12 = G(0, 1) * G(2, 0) - G(0, 0) * G(2, 1);
    const double c22 = G(0, 0) * G(1, 1) - G(0, 1) * G(1, 0);
    // G is symmetric: so is its inverse
    *inverse << c00 * inv, c01 * inv, c02 * inv,
                c01 * inv, c11 * inv, c12 * inv,
                c02 * inv, c12 * inv, c22 * inv;
    return true;
  }
}

// The rows of T: two unit vectors that with n / |n| form an orthonormal basis (the branch-free
// construction of Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 6(1), 2017).
Eigen::Matrix<double, 2, 3> PlaneBasis(const Eigen::Vector3d& n) {
  const Eigen::Vector3d u = n.normalized();
  const double sign = std::copysign(1.0, u.z());
  const double a = -1.0 / (sign + u.z());
  const double b = u.x() * u.y() * a;
  Eigen::Matrix<double, 2, 3> T;
  T << 1.0 + sign * u.x() * u.x() * a, sign * b, -sign * u.x(),
       b, sign + u.y() * u.y() * a, -u.y();
  return T;
}

// One priority level on fixed-size matrices: x += (A P)^+ (b - A x); P = P (I - (A P)^+ (A P)),
// where P is the null-space projector of the levels above (N_i of Eq. (6)).
//
// Two shortcuts, each exact in exact arithmetic: the first level has P = I (A P = A); and while
// every level so far was solved without damping (each eigenvalue of A P (A P)^T at least eps^2),
// P is a true orthogonal projector, P^2 = P = P^T, so P (A P)^+ = P P A^T G^-1 = (A P)^+ and the
// product P (A P)^+ is skipped. A damped level ends the second shortcut for the levels below it.
template <int N>
struct PriorityStack {
  static constexpr int kMax = N == Eigen::Dynamic ? kMaxJoints : N;
  using Vec = Eigen::Matrix<double, N, 1, 0, kMax, 1>;
  using Mat = Eigen::Matrix<double, N, N, 0, kMax, kMax>;
  Vec x;
  Mat P;
  bool projector = true;  // P is an orthogonal projector: no level so far was damped
  int rank = 0;           // the rows the levels have taken (0: P = I); while projector, n - rank(P)
  explicit PriorityStack(int n) : x(Vec::Zero(n)), P(Mat::Identity(n, n)) {}

  // What a level leaves for the projector's update: P -= P (A P)^+ (A P).
  template <int M>
  struct Update {
    Eigen::Matrix<double, M, N, M == 1 ? Eigen::RowMajor : Eigen::ColMajor, M, kMax> AN;
    Eigen::Matrix<double, N, M, 0, kMax, M> AN_pinv;
    bool undamped = true;
  };

  // One level's solution, x += (A P)^+ (b - A x), without the projector's update: the last level
  // of a stack, and a look-ahead that may be thrown away, need no new P.
  template <int M, typename DerivedA, typename DerivedB>
  Update<M> Solve(const Eigen::MatrixBase<DerivedA>& A_in, const Eigen::MatrixBase<DerivedB>& b, double eps,
                  double lambda) {
    using Row = Eigen::Matrix<double, M, N, M == 1 ? Eigen::RowMajor : Eigen::ColMajor, M, kMax>;
    const Row A = A_in;
    Update<M> u;
    if (rank == 0) {  // P = I
      u.AN = A;
    } else {
      u.AN.noalias() = A * P;
    }
    if constexpr (M == 1) {
      const double s2 = u.AN.squaredNorm();
      u.undamped = s2 >= eps * eps;
      u.AN_pinv = u.AN.transpose() * InverseWeight(s2, eps, lambda);
    } else {
      const Eigen::Matrix<double, M, M> G = u.AN * u.AN.transpose();
      Eigen::Matrix<double, M, M> inner;
      u.undamped = InverseIfConditioned<M>(G, eps * eps, &inner);
      if (!u.undamped) {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, M, M>> eigen;
        eigen.computeDirect(G);
        Eigen::Matrix<double, M, 1> w;
        for (int i = 0; i < M; ++i) w[i] = InverseWeight(eigen.eigenvalues()[i], eps, lambda);
        inner = eigen.eigenvectors() * w.asDiagonal() * eigen.eigenvectors().transpose();
      }
      u.AN_pinv.noalias() = u.AN.transpose() * inner;
    }
    const Eigen::Matrix<double, M, 1> residual = b - A * x;
    x.noalias() += u.AN_pinv * residual;
    return u;
  }

  // Whether projecting u leaves P = 0 (in exact arithmetic): P, the orthogonal projector onto the
  // directions no level has taken, would have rank n - rank - M <= 0, and no level below could
  // change x. Six joints reach it at the yaw level when every level is undamped.
  template <int M>
  bool Exhausts(const Update<M>& u, int n) const {
    return projector && u.undamped && rank + M >= n;
  }

  template <int M>
  void Project(const Update<M>& u) {
    if (projector) {
      P.noalias() -= u.AN_pinv * u.AN;
    } else {
      const Eigen::Matrix<double, N, M, 0, kMax, M> P_pinv = P * u.AN_pinv;
      P.noalias() -= P_pinv * u.AN;
    }
    projector = projector && u.undamped;
    rank += M;
  }

  template <int M, typename DerivedA, typename DerivedB>
  void Level(const Eigen::MatrixBase<DerivedA>& A_in, const Eigen::MatrixBase<DerivedB>& b, double eps,
             double lambda) {
    Project<M>(Solve<M>(A_in, b, eps, lambda));
  }
};

}  // namespace

template <int N>
void TaskPriorityController::SolveStack(const StackInputs& s, const ControllerInput& in, ControllerOutput* out,
                                        JointVector* x_out) {
  const ControllerParams& P = params_;
  const bool robust = P.mode == Mode::kRobust;
  LevelTerms& t = *s.terms;
  // the analytic Jacobian as a 6 x N matrix: every level's rows are fixed-size blocks of it (the
  // terms' copies in LevelTerms are for tests and logs)
  const Eigen::Map<const Eigen::Matrix<double, 6, N>> J(kin_.J.data(), 6, n_);
  const auto J_v = J.template topRows<3>();
  // the yaw and null-space levels use the projector Level 3 leaves; Table 1 ends with Level 3
  const bool levels_below_3 = robust && (P.hold_yaw || P.damp_null_space);
  PriorityStack<N> stack(n_);
  stack.template Level<2>(J.template middleRows<2>(3), t.b1, P.pinv_epsilon, s.lambda);  // LC20-LC21
  out->x_level[0] = stack.x;

  // LC16-LC17: Level 2, Eq. (15)
  bool level3_done = false;
  if (s.reaching_law && !t.approach_active) {
    // fix (g), one period ahead: would levels 1 and 3 push phi_d above zero by the next period?
    // (Solve changes only x, not P: the look-ahead keeps Level 1's x to go back to.)
    const typename PriorityStack<N>::Vec x1 = stack.x;
    const auto level3 = stack.template Solve<3>(J_v, t.b3, P.pinv_epsilon, s.lambda);
    const double phi_dot = s.n_Jv_qdot + P.K2 * s.n.dot(J_v * stack.x + s.bias.template head<3>());
    t.approach_active = t.phi_d + s.Ts * phi_dot > 0.0;
    if (!t.approach_active) {  // level 2 stays inactive: that is the solution of levels 1-3
      out->x_level[1] = x1;
      if (levels_below_3) stack.template Project<3>(level3);
      level3_done = true;
    } else {
      stack.x = x1;
    }
  }
  const double pos_phi = t.approach_active ? 1.0 : 0.0;
  const Eigen::Matrix<double, 1, N, Eigen::RowMajor, 1, PriorityStack<N>::kMax> A2 =
      P.K2 * pos_phi * s.n.transpose() * J_v;
  t.A2 = A2;
  if (s.reaching_law) {
    // phi_d_dot = -min(u2, phi_d / Ts): never more than u2, and no overshoot past phi_d = 0
    t.b2 = -pos_phi * (std::min(P.u2, t.phi_d / s.Ts) + s.n_Jv_qdot) - P.K2 * pos_phi * s.n.dot(s.bias.template head<3>());
  } else {
    t.b2 = -pos_phi * P.u2 - P.K2 * pos_phi * s.n.dot(s.bias.template head<3>());
  }

  // LC22-LC24: levels 2 and 3 (an inactive level 2 has A2 = 0 and changes nothing)
  if (!level3_done) {
    bool level2_exact = false;
    if (t.approach_active) {
      const auto level2 = stack.template Solve<1>(A2, Eigen::Matrix<double, 1, 1>(t.b2), P.pinv_epsilon, s.lambda);
      stack.template Project<1>(level2);
      level2_exact = level2.undamped;
    }
    out->x_level[1] = stack.x;
    if (level2_exact) {
      // Level 2's row K2 n^T J_v is n^T times Level 3's A3 = J_v, and a single row solved without
      // damping leaves A2 P = 0 (whatever the levels above): n^T A3 P = 0, A3 P has rank 2 at most
      // and its 3 x 3 G = (A3 P)(A3 P)^T is singular by construction. With T the 2 x 3 orthonormal
      // basis of the plane normal to n, [T; n^T] A3 P = [T A3 P; 0], so (A3 P)^+ = (T A3 P)^+ T
      // exactly, with the same nonzero singular values and so the same damping: Level 3 is solved
      // as the two rows T A3, T b3 (a 2 x 2 inverse where the 3 x 3 case needed an eigen
      // decomposition, and an undamped level keeps P a projector for the levels below).
      const Eigen::Matrix<double, 2, 3> T = PlaneBasis(s.n);
      const auto level3 = stack.template Solve<2>(T * J_v, T * t.b3, P.pinv_epsilon, s.lambda);
      if (levels_below_3) stack.template Project<2>(level3);
    } else {
      const auto level3 = stack.template Solve<3>(J_v, t.b3, P.pinv_epsilon, s.lambda);
      if (levels_below_3) stack.template Project<3>(level3);
    }
  }
  out->x_level[2] = stack.x;
  bool null_space_empty = false;
  if (robust && P.hold_yaw) {  // fix (c)
    t.A4 = kin_.J.row(5);
    t.b4 = P.Kp_yaw * Wrap(yaw_hold_ - kin_.p[5]) - P.Kd_yaw * kin_.p_dot[5] - s.bias[5];
    const auto level4 = stack.template Solve<1>(J.template row(5), Eigen::Matrix<double, 1, 1>(t.b4), P.pinv_epsilon,
                                                s.lambda);
    if (P.damp_null_space) {
      if (stack.Exhausts(level4, n_)) {
        null_space_empty = true;  // the damping level below would add P (b - x) = 0
      } else {
        stack.template Project<1>(level4);
      }
    }
  } else {
    t.A4.resize(1, n_);
    t.A4.setZero();
    t.b4 = 0.0;
  }
  if (robust && P.damp_null_space && !null_space_empty) {  // fix (d): the projector is its own pseudoinverse
    typename PriorityStack<N>::Vec b = -P.null_space_damping * in.q_dot;
    if (n_ > 6) b += P.null_space_centering * (mid_ - in.q);
    stack.x += stack.P * (b - stack.x);
  }
  *x_out = stack.x;
}

namespace {
}  // namespace

const char* HoldReasonText(HoldReason reason) {
  switch (reason) {
    case HoldReason::kNone: return "";
    case HoldReason::kRobotStateNotFinite: return "robot state not finite";
    case HoldReason::kRobotStateStale: return "robot state stale";
    case HoldReason::kVisionInvalid: return "no vision data (d, n)";
    case HoldReason::kVisionNotFinite: return "vision data not finite";
    case HoldReason::kVisionStale: return "vision data stale";
    case HoldReason::kReferenceInvalid: return "no operator reference";
    case HoldReason::kNotEngaged: return "operator not engaged (deadman released)";
    case HoldReason::kReferenceNotFinite: return "operator reference not finite";
    case HoldReason::kReferenceStale: return "operator reference stale";
    case HoldReason::kKinematics: return "kinematics singular or failed";
  }
  return "unknown";
}

TaskPriorityController::TaskPriorityController(const kinematics::Chain& chain, const ControllerParams& params)
    : chain_(chain), params_(params), n_(chain.num_joints()) {
  auto require = [&](bool ok, const char* field, const char* reason) {
    if (!ok) throw ConfigError("", std::string("controller.") + field, reason);
  };
  const auto& p = params_;
  require(p.Ts > 0.0 && p.Ts <= 1.0, "Ts", "must be in (0, 1] s");
  require(p.Kp1 > 0 && p.Kd1 > 0 && p.Kp3 > 0 && p.Kd3 > 0, "Kp/Kd", "gains must be positive");
  require(p.u1 >= 0 && p.u2 > 0 && p.u3 >= 0, "u", "switching gains must be >= 0 (u2 > 0)");
  require(p.eps_d >= 0 && p.K2 > 0, "eps_d/K2", "eps_d must be >= 0 and K2 > 0");
  require(p.pinv_epsilon > 0 && p.pinv_damping >= 0, "pinv_epsilon", "must be positive");
  require(p.orientation_filter_hz > 0 && p.orientation_rate_limit > 0 && p.orientation_accel_limit > 0,
          "orientation_filter", "filter frequency and limits must be positive");
  require(p.max_input_age > 0, "max_input_age", "must be positive");

  lower_ = chain.lower_limits();
  upper_ = chain.upper_limits();
  velocity_limits_ = chain.velocity_limits();
  accel_limits_.resize(n_);
  brake_distance_.resize(n_);
  mid_.resize(n_);
  for (int i = 0; i < n_; ++i) {
    const double a = p.acceleration_limits[static_cast<size_t>(i)];
    require(a >= 0, "acceleration_limits", "must be >= 0");
    accel_limits_[i] = a > 0 ? a : 2.0 * velocity_limits_[i];
    brake_distance_[i] = velocity_limits_[i] * velocity_limits_[i] / (2.0 * accel_limits_[i]) + velocity_limits_[i] * p.Ts;
    mid_[i] = std::isfinite(lower_[i]) ? 0.5 * (lower_[i] + upper_[i]) : 0.0;
  }
  q_c_ = JointVector::Zero(n_);
  q_dot_c_ = JointVector::Zero(n_);
  inv_Ts_ = 1.0 / p.Ts;
}

Eigen::Vector2d TaskPriorityController::OrientationOfVector(const Eigen::Vector3d& n, double yaw) {
  return OrientationOfVector(n, std::cos(yaw), std::sin(yaw));
}

Eigen::Vector2d TaskPriorityController::OrientationOfVector(const Eigen::Vector3d& n, double c, double s) {
  // tool z in B is Rz(yaw) (sin(b) cos(a), -sin(a), cos(b) cos(a)) for R = Rz Ry(b) Rx(a)
  const Eigen::Vector3d m(c * n.x() + s * n.y(), -s * n.x() + c * n.y(), n.z());  // Rz(-yaw) n
  const double side = m.z() >= 0.0 ? 1.0 : -1.0;  // picks cos(pitch) >= 0
  // n is a unit normal (Step checks it; the other callers pass normals): no over- or underflow
  // for hypot to guard
  const double roll = Atan2(-m.y(), side * std::sqrt(m.x() * m.x() + m.z() * m.z()));
  const double pitch = Atan2(side * m.x(), side * m.z());
  return {roll, pitch};
}

void TaskPriorityController::Reset(const JointVector& q, const JointVector& q_dot) {
  q_c_ = q;
  q_dot_c_ = q_dot;
  started_ = true;
  history_ = 0;
  filter_started_ = false;
  chain_.Evaluate(q, q_dot, &kin_);
  yaw_hold_ = kin_.p[5];
}

void TaskPriorityController::FilterOrientation(const Eigen::Vector2d& o_ref_raw, LevelTerms* t) {
  const double Ts = params_.Ts;
  if (!filter_started_) {
    o_filter_ = o_ref_raw;
    o_filter_dot_.setZero();
    filter_started_ = true;
  }
  const double w = 2.0 * std::numbers::pi * params_.orientation_filter_hz;
  const Eigen::Vector2d error = Wrap(o_ref_raw - o_filter_);
  Eigen::Vector2d accel = w * w * error - 2.0 * w * o_filter_dot_;
  accel = accel.cwiseMax(-params_.orientation_accel_limit).cwiseMin(params_.orientation_accel_limit);
  Eigen::Vector2d rate = (o_filter_dot_ + accel * Ts)
                             .cwiseMax(-params_.orientation_rate_limit)
                             .cwiseMin(params_.orientation_rate_limit);
  t->o_ref_ddot = (rate - o_filter_dot_) / Ts;
  o_filter_dot_ = rate;
  o_filter_ = Wrap(Eigen::Vector2d(o_filter_ + rate * Ts));
  t->o_ref = o_filter_;
  t->o_ref_dot = o_filter_dot_;
}

bool TaskPriorityController::Hold(HoldReason reason, ControllerOutput* out) {
  out->holding = true;
  out->hold_reason = reason;
  JointVector x(n_);
  for (int i = 0; i < n_; ++i) {
    x[i] = std::clamp(-q_dot_c_[i] / params_.Ts, -accel_limits_[i], accel_limits_[i]);
  }
  for (auto& level : out->x_level) level = x;
  ApplyLimitsAndIntegrate(x, out);
  history_ = 0;  // the reference differences restart when the controller resumes
  filter_started_ = false;
  resume_pending_ = true;
  return false;
}

void TaskPriorityController::ApplyLimitsAndIntegrate(const JointVector& x, ControllerOutput* out) {
  switch (n_) {
    case 6: return LimitAndIntegrate<6>(x, out);
    case 7: return LimitAndIntegrate<7>(x, out);
    default: return LimitAndIntegrate<Eigen::Dynamic>(x, out);
  }
}

// N: the joint count when it is known at compile time (the loops' bounds constant), or Dynamic.
template <int N>
void TaskPriorityController::LimitAndIntegrate(const JointVector& x_in, ControllerOutput* out) {
  const int n = N == Eigen::Dynamic ? n_ : N;
  const double Ts = params_.Ts, inv_Ts = inv_Ts_;
  const bool enforce = params_.enforce_limits;
  out->limited = false;
  std::array<double, kinematics::kMaxJoints> x{}, x_lo{}, x_hi{};
  // never integrate a NaN: a joint without a finite acceleration brakes in one period
  for (int i = 0; i < n; ++i) x[i] = std::isfinite(x_in[i]) ? x_in[i] : -q_dot_c_[i] * inv_Ts;
  if (enforce) {
    bool zero_allowed = true;  // every band holds 0: the solution can be scaled down as a whole
    double scale = 1.0;        // the largest that brings every joint into its band
    for (int i = 0; i < n; ++i) {
      // each joint's band of accelerations this period: its acceleration limit, its velocity
      // limit, and the braking speed, the highest from which it can still stop within the
      // distance d to its position limit at deceleration a when it first moves one period at
      // that speed: sqrt(a^2 Ts^2 + 2 a d) - a Ts (0 at or past the limit). Farther than
      // brake_distance_ from a limit it exceeds the velocity limit (braking(d) > v <=> d > v^2 /
      // (2a) + v Ts), so the square root is taken only near a limit.
      const double a = accel_limits_[i], v = velocity_limits_[i], q_dot = q_dot_c_[i];
      auto braking = [&](double d) {
        const double aTs = a * Ts;
        return d > 0.0 ? std::sqrt(aTs * aTs + 2.0 * a * d) - aTs : 0.0;
      };
      const double to_upper = upper_[i] - q_c_[i], to_lower = q_c_[i] - lower_[i];
      const double v_hi = to_upper > brake_distance_[i] ? v : std::min(v, braking(to_upper));
      const double v_lo = to_lower > brake_distance_[i] ? -v : std::max(-v, -braking(to_lower));
      double hi = std::min(a, (v_hi - q_dot) * inv_Ts);
      double lo = std::max(-a, (v_lo - q_dot) * inv_Ts);
      if (lo > hi) lo = hi = q_dot > v_hi ? -a : a;  // cannot reach the band in one period: brake
      zero_allowed &= lo <= 0.0 && hi >= 0.0;
      // within the band clamped / x = 1; x = 0 gives 0 / 0, which std::min(scale, NaN) passes
      // over; no branch on the band (the bench's random inputs leave 73 % of periods scaled, and
      // such a branch mispredicted)
      const double clamped = std::min(std::max(x[i], lo), hi);
      scale = std::min(scale, clamped / x[i]);
      x_lo[i] = lo;
      x_hi[i] = hi;
    }
    // A solution outside some joint's band is scaled down as a whole, not clipped joint by joint:
    // clipping one joint changes the direction of the motion, and with it what the levels above
    // Level 3 guaranteed (measured: a 7R arm with 2.1 rad/s joints pressed to 1.18 mm of the
    // door, under eps_d = 2 mm, when its wrist saturated on the door's concave line; scaled: 2.02
    // mm). That needs every band to hold 0.
    if (zero_allowed && scale < 1.0) {
      for (int i = 0; i < n; ++i) x[i] *= scale;
      out->limited = true;
    }
    // the band itself (a joint that must brake: clipped, as before)
    bool clipped = false;
    for (int i = 0; i < n; ++i) {
      const double clamped = std::min(std::max(x[i], x_lo[i]), x_hi[i]);
      clipped |= std::abs(clamped - x[i]) > 1e-12;
      x[i] = clamped;
    }
    out->limited |= clipped;
  }
  out->q_ddot_c.resize(n);
  bool outside = false;
  for (int i = 0; i < n; ++i) {
    out->q_ddot_c[i] = x[i];
    q_dot_c_[i] += x[i] * Ts;     // LC25
    q_c_[i] += q_dot_c_[i] * Ts;  // LC26
    outside |= q_c_[i] > upper_[i] || q_c_[i] < lower_[i];
  }
  if (enforce && outside) {  // last resort; the braking speed prevents it
    for (int i = 0; i < n; ++i) {
      if (q_c_[i] > upper_[i] || q_c_[i] < lower_[i]) {
        q_c_[i] = std::clamp(q_c_[i], lower_[i], upper_[i]);
        q_dot_c_[i] = 0.0;
      }
    }
    out->limited = true;
  }
  out->q_c = q_c_;
  out->q_dot_c = q_dot_c_;
}

bool TaskPriorityController::Step(const ControllerInput& in, ControllerOutput* out) {
  const ControllerParams& P = params_;
  const bool robust = P.mode == Mode::kRobust;
  const double Ts = P.Ts;
  LevelTerms& t = out->terms;
  out->holding = false;
  out->hold_reason = HoldReason::kNone;

  // inputs: never let a non-finite or stale value reach a command
  if (in.q.size() != n_ || in.q_dot.size() != n_ || !in.q.allFinite() || !in.q_dot.allFinite()) {
    if (!started_) {
      out->q_c = q_c_;
      out->q_dot_c = q_dot_c_;
      out->q_ddot_c = JointVector::Zero(n_);
      out->holding = true;
      out->hold_reason = HoldReason::kRobotStateNotFinite;
      return false;
    }
    return Hold(HoldReason::kRobotStateNotFinite, out);
  }
  if (!started_) Reset(in.q, in.q_dot);
  const double now = in.time_s;
  if (now - in.robot_stamp_s > P.max_input_age) return Hold(HoldReason::kRobotStateStale, out);
  if (!in.vision_valid) return Hold(HoldReason::kVisionInvalid, out);
  if (!std::isfinite(in.d) || !in.n.allFinite() || std::abs(in.n.norm() - 1.0) > 1e-3) {
    return Hold(HoldReason::kVisionNotFinite, out);
  }
  if (now - in.vision_stamp_s > P.max_input_age) return Hold(HoldReason::kVisionStale, out);
  if (!in.reference_valid) return Hold(HoldReason::kReferenceInvalid, out);
  if (!in.engaged) return Hold(HoldReason::kNotEngaged, out);
  if (!in.p_ref.allFinite()) return Hold(HoldReason::kReferenceNotFinite, out);
  if (now - in.reference_stamp_s > P.max_input_age) return Hold(HoldReason::kReferenceStale, out);

  // LC1-LC4: kinematics, Eqs. (1)-(3)
  const bool jdot = robust && P.include_jdot_qdot;  // Table 1 has no J_dot q_dot: not computed without it
  const auto bias_terms = jdot ? kinematics::Chain::Bias::kCompute : kinematics::Chain::Bias::kSkip;
  if (chain_.Evaluate(in.q, in.q_dot, &kin_, kinematics::Chain::kMinCosPitch, bias_terms) != kinematics::Status::kOk) {
    return Hold(HoldReason::kKinematics, out);
  }
  out->p = kin_.p;
  if (resume_pending_) {
    yaw_hold_ = kin_.p[5];
    resume_pending_ = false;
  }
  const auto J_v = kin_.J.topRows<3>();
  const auto M1J = kin_.J.middleRows<2>(3);
  const Eigen::Vector2d o = kin_.p.segment<2>(3);
  const Eigen::Vector2d o_dot = kin_.p_dot.segment<2>(3);
  const Eigen::Vector3d p_bar = kin_.p.head<3>();
  const Eigen::Vector3d p_bar_dot = kin_.p_dot.head<3>();
  const kinematics::Vector6 bias = jdot ? kin_.J_dot_q_dot : kinematics::Vector6::Zero();

  // LC2: the roll/pitch reference from n, at the current yaw
  const Eigen::Vector2d o_ref_raw = OrientationOfVector(in.n, kin_.cos_yaw, kin_.sin_yaw);

  // LC6-LC9: reference derivatives
  if (robust && P.filter_orientation_reference) {
    FilterOrientation(o_ref_raw, &t);  // fix (a)
  } else {
    t.o_ref = o_ref_raw;
    t.o_ref_dot = history_ >= 1 ? Eigen::Vector2d(Wrap(Eigen::Vector2d(o_ref_raw - o_ref_prev_)) / Ts)
                                : Eigen::Vector2d::Zero();
    t.o_ref_ddot = history_ >= 2 ? Eigen::Vector2d((t.o_ref_dot - o_ref_dot_prev_) / Ts) : Eigen::Vector2d::Zero();
  }
  const Eigen::Vector3d p_ref_dot = history_ >= 1 ? Eigen::Vector3d((in.p_ref - p_ref_prev_) / Ts) : Eigen::Vector3d::Zero();
  const Eigen::Vector3d p_ref_ddot =
      history_ >= 2 ? Eigen::Vector3d((p_ref_dot - p_ref_dot_prev_) / Ts) : Eigen::Vector3d::Zero();

  // LC5: the approach constraint, Eqs. (12)-(13)
  const bool on_command = robust && P.approach_on_command;
  // J_v q_dot of the measured velocity is the kinematics' p_dot
  const double n_Jv_qdot = on_command ? in.n.dot(J_v * q_dot_c_) : in.n.dot(p_bar_dot);
  t.phi_d = P.eps_d - in.d + P.K2 * n_Jv_qdot;
  t.approach_active = t.phi_d > 0.0;

  // LC10-LC13: errors
  t.e_o = Wrap(Eigen::Vector2d(t.o_ref - o));
  const Eigen::Vector2d e_o_dot = t.o_ref_dot - o_dot;
  t.e_p = in.p_ref - p_bar;
  const Eigen::Vector3d e_p_dot = p_ref_dot - p_bar_dot;

  // the switching terms: sign() per axis (Table 1) or along the sliding vector (fix (f))
  const bool vector_switching = robust && P.vector_switching;
  auto switching = [&](const auto& s_vec, double band) {
    using V = std::decay_t<decltype(s_vec)>;
    if (!vector_switching) return V(SignOf(s_vec));
    return V(s_vec / std::max(s_vec.norm(), band));
  };

  // LC14-LC15: Level 1, Eq. (11)
  const Eigen::Vector2d s1 = e_o_dot + (P.Kp1 / P.Kd1) * t.e_o;
  t.A1 = M1J;
  t.b1 = t.o_ref_ddot + P.Kd1 * e_o_dot + P.Kp1 * t.e_o + switching(s1, P.switching_band_1) * P.u1 -
         bias.segment<2>(3);
  // LC18-LC19: Level 3, Eq. (17)
  const Eigen::Vector3d s3 = e_p_dot + (P.Kp3 / P.Kd3) * t.e_p;
  t.A3 = J_v;
  t.b3 = p_ref_ddot + P.Kd3 * e_p_dot + P.Kp3 * t.e_p + switching(s3, P.switching_band_3) * P.u3 - bias.head<3>();

  const double lambda = robust ? P.pinv_damping : 0.0;
  const bool reaching_law = robust && P.approach_reaching_law;
  // LC20-LC24 and the robust levels below them, with fixed-size matrices for 6 and 7 joints
  StackInputs stack{&t, bias, n_Jv_qdot, in.n, lambda, reaching_law, Ts};
  JointVector x(n_);
  if (n_ == 6) {
    SolveStack<6>(stack, in, out, &x);
  } else if (n_ == 7) {
    SolveStack<7>(stack, in, out, &x);
  } else {
    SolveStack<Eigen::Dynamic>(stack, in, out, &x);
  }

  // LC28-LC31
  o_ref_dot_prev_ = t.o_ref_dot;
  o_ref_prev_ = o_ref_raw;
  p_ref_dot_prev_ = p_ref_dot;
  p_ref_prev_ = in.p_ref;
  history_ = std::min(history_ + 1, 2);

  // LC25-LC26, within the limits
  ApplyLimitsAndIntegrate(x, out);
  return true;
}

}  // namespace avt::control
