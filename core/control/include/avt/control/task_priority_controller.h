// The paper's high-level controller (Section 4, Table 1), and what a real cell adds to it.
//
// Every period Ts, from the measured q, q_dot, the operator's tool-position reference p_ref and
// the vision data {d, n} (d: distance from the tool to the nearest workpiece point, n: unit
// vector from the tool towards it), three prioritised levels give equations A_i x = b_i (Eq. 4)
// in the commanded joint acceleration x = q_ddot_c:
//
//   Level 1, orientation (Eq. 11): A1 = M1 J, the roll and pitch rows of the analytic Jacobian;
//     b1 = o_ref_ddot + Kd1 e_o_dot + Kp1 e_o + sign(e_o_dot + (Kp1/Kd1) e_o) u1
//     with o_ref the roll/pitch that put the tool z-axis along n.
//   Level 2, approach (Eqs. 9, 12-16): phi_d = eps_d - d + K2 n^T J_v q_dot <= 0 is kept by the
//     non-conventional sliding mode: A2 = K2 pos(phi_d) n^T J_v, b2 = -pos(phi_d) u2.
//   Level 3, teleoperation (Eq. 17): A3 = J_v,
//     b3 = p_ref_ddot + Kd3 e_p_dot + Kp3 e_p + sign(e_p_dot + (Kp3/Kd3) e_p) u3.
//
// solved by the recursive task-priority method (Eqs. 5-6) and integrated twice (Table 1, LC25-26):
// q_dot_c += x Ts, q_c += q_dot_c Ts.
//
// Mode::kPaperExact is Table 1 to the letter: reference derivatives by finite differences, no
// J_dot q_dot, yaw free, truncated pseudoinverses. Mode::kRobust (the default) fixes the weak
// points found when Table 1 was simulated on a door with a concave style line; each fix is a flag
// of ControllerParams and has a test that fails without it:
//   (a) filter_orientation_reference: o_ref goes through a critically damped second-order filter
//       whose rate and acceleration are bounded; its derivatives are the filter's states, not
//       finite differences of a reference that jumps ~14 deg in one period above a crease.
//   (b) include_jdot_qdot: each b_i is corrected by the J_dot q_dot of its rows (Eq. 3), which
//       Table 1 omits and which reaches ~5 rad/s^2 at crease crossings, far above u1.
//   (c) hold_yaw: a fourth level, below Level 3, holds the tool yaw where it was at reset (the
//       paper leaves yaw free, and it drifts several deg/s).
//   (d) damp_null_space: a last level damps the joint velocity left in the null space of the
//       levels above (7-joint arms: and pulls the joints towards mid-range).
//   (e) damped pseudoinverses (pinv_damping > 0): singular values below pinv_epsilon are damped
//       smoothly instead of being dropped, so the command does not jump near singularities.
//   (f) vector_switching: the switching terms of Levels 1 and 3 act along the sliding vector s
//       (u s / max(|s|, band)) instead of sign() per axis. Per axis, the Level 3 term keeps a
//       component along every world axis even when Level 2 blocks the motion into the surface,
//       and its projection on the surface plane holds the tool ~1.6 mm beside the reference.
//   (g) approach_reaching_law: Level 2 asks for phi_d_dot = -min(u2, phi_d / Ts), with the drift
//       n^T J_v q_dot that Eq. (15) leaves to u2, instead of -u2 whatever phi_d is. With Ts =
//       0.01 s and u2 = 0.45, -u2 overshoots phi_d by up to 4.5 mm per period: the tool chatters
//       and rests ~1.8 mm above eps_d instead of at it.
//   (h) approach_on_command (off by default; on in the shipped real-robot cell): the velocity in
//       phi_d = eps_d - d + K2 n^T J_v q_dot is the commanded q_dot_c (the integrator's own state)
//       instead of the measured q_dot. The reaching law of (g) is a velocity loop of gain 1/Ts;
//       through a robot's report delay (KUKA RSI at 12 ms: ~30 ms from command to measured
//       motion) it limit-cycles, and K2 = 2.5 s turns the cycle's approach speed into height:
//       the tool hovers 5-11 mm above eps_d and never touches. On the command there is no delay
//       in that loop; d, the position, is still measured. Off by default so that the simulated
//       cells' published figures stay those of Table 1's measured velocity (their robots report
//       at once and it changes them by < 0.2 mm); a robot behind a network wants it on.
//
// Safety, in both modes (the paper is silent; a real controller needs it):
//   - joint position, velocity and acceleration limits are never exceeded: after the levels, each
//     joint's acceleration is clamped so that its velocity stays within the URDF limit and the
//     joint can always brake to a stop before its position limit;
//   - a non-finite or stale input (robot state, vision, reference) never reaches a command: the
//     controller holds — decelerates every joint to zero velocity at its acceleration limit —
//     and reports why.
//
// Units: m, rad, s. Frames: everything in the robot base frame B.
#pragma once

#include <array>
#include <cstdint>

#include <Eigen/Core>

#include "avt/kinematics/chain.h"

namespace avt::control {

using kinematics::JointVector;
using kinematics::kMaxJoints;

enum class Mode : uint8_t { kRobust, kPaperExact };

struct ControllerParams {
  Mode mode = Mode::kRobust;
  double Ts = 0.01;  // s, sampling period (Section 5.2)

  // Section 5.2
  double Kp1 = 1.5, Kd1 = 1.8, u1 = 0.01;   // Level 1 (1/s^2, 1/s, rad/s^2)
  double eps_d = 0.002, K2 = 2.5, u2 = 0.45;  // Level 2 (m, s, m/s^2)
  double Kp3 = 2.0, Kd3 = 4.2, u3 = 0.01;   // Level 3 (1/s^2, 1/s, m/s^2)

  // the fixes of Mode::kRobust; ignored (off) in kPaperExact
  bool filter_orientation_reference = true;
  double orientation_filter_hz = 1.5;        // natural frequency of the reference filter
  double orientation_rate_limit = 1.0;       // rad/s, of the filtered reference
  double orientation_accel_limit = 4.0;      // rad/s^2, of the filtered reference
  bool include_jdot_qdot = true;
  bool hold_yaw = true;
  double Kp_yaw = 1.5, Kd_yaw = 1.8;         // the yaw level's PD (1/s^2, 1/s)
  bool damp_null_space = true;
  double null_space_damping = 2.0;           // 1/s: x = -damping * q_dot in the null space
  double null_space_centering = 0.5;         // 1/s^2: 7-joint arms, pull towards mid-range
  double pinv_damping = 0.02;                // lambda_max of the damped pseudoinverse
  bool vector_switching = true;
  double switching_band_1 = 0.01;            // rad: below |s| the Level 1 switching term is linear
  double switching_band_3 = 0.005;           // m: the same for Level 3
  bool approach_reaching_law = true;
  bool approach_on_command = false;          // fix (h)

  // both modes
  double pinv_epsilon = 1e-3;  // singular values below this are damped (robust) or dropped (paper)
  bool enforce_limits = true;  // position, velocity, acceleration limits (leave on outside tests)
  std::array<double, kMaxJoints> acceleration_limits{};  // rad/s^2; 0: 2 x the velocity limit / s
  double max_input_age = 0.1;  // s: older robot state, vision or reference makes the controller hold
};

// Why the controller holds the robot (decelerates to rest) instead of following the levels.
enum class HoldReason : uint8_t {
  kNone = 0,
  kRobotStateNotFinite,
  kRobotStateStale,
  kVisionInvalid,
  kVisionNotFinite,
  kVisionStale,
  kReferenceInvalid,
  kNotEngaged,  // the operator released the deadman
  kReferenceNotFinite,
  kReferenceStale,
  kKinematics,  // a representation singularity (pitch = +-90 deg) or a kinematics error
};
const char* HoldReasonText(HoldReason reason);

struct ControllerInput {
  double time_s = 0.0;
  JointVector q, q_dot;         // measured
  double robot_stamp_s = 0.0;
  Eigen::Vector3d p_ref = Eigen::Vector3d::Zero();  // m, B
  bool reference_valid = false;
  bool engaged = true;          // the deadman is held (false: stop smoothly)
  double reference_stamp_s = 0.0;
  double d = 0.0;               // m
  Eigen::Vector3d n = Eigen::Vector3d::UnitZ();  // unit, B, from the tool towards the surface
  bool vision_valid = false;
  double vision_stamp_s = 0.0;
};

// The matrices and vectors of the levels for one period (for tests and logs).
struct LevelTerms {
  Eigen::Matrix<double, 2, Eigen::Dynamic, 0, 2, kMaxJoints> A1;
  Eigen::Vector2d b1 = Eigen::Vector2d::Zero();
  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxJoints> A2;
  double b2 = 0.0;
  Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, kMaxJoints> A3;
  Eigen::Vector3d b3 = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor, 1, kMaxJoints> A4;  // yaw (robust, hold_yaw)
  double b4 = 0.0;
  Eigen::Vector2d o_ref = Eigen::Vector2d::Zero();      // rad, roll and pitch reference
  Eigen::Vector2d o_ref_dot = Eigen::Vector2d::Zero();
  Eigen::Vector2d o_ref_ddot = Eigen::Vector2d::Zero();
  Eigen::Vector2d e_o = Eigen::Vector2d::Zero();        // rad
  Eigen::Vector3d e_p = Eigen::Vector3d::Zero();        // m
  double phi_d = 0.0;                                   // m
  bool approach_active = false;                         // pos(phi_d)
};

struct ControllerOutput {
  JointVector q_c, q_dot_c, q_ddot_c;  // the command (rad, rad/s, rad/s^2)
  std::array<JointVector, 3> x_level;  // the solution after levels 1, 2, 3 (before limits)
  kinematics::Vector6 p = kinematics::Vector6::Zero();  // the measured pose, Eq. (1)
  LevelTerms terms;
  bool holding = false;
  HoldReason hold_reason = HoldReason::kNone;
  bool limited = false;  // a joint limit clipped the command this period
};

class TaskPriorityController {
 public:
  // Throws avt::ConfigError when a parameter is out of range (non-positive gains, Ts, ...).
  TaskPriorityController(const kinematics::Chain& chain, const ControllerParams& params);

  // Starts from the measured state: q_c = q, q_dot_c = q_dot, the yaw to hold = the current yaw,
  // the reference filters at the current orientation. [main-thread]
  void Reset(const JointVector& q, const JointVector& q_dot);

  // One period. Allocates nothing, never throws. Returns false when it holds the robot.
  bool Step(const ControllerInput& input, ControllerOutput* output);

  const ControllerParams& params() const { return params_; }
  const kinematics::Chain& chain() const { return chain_; }
  const JointVector& acceleration_limits() const { return accel_limits_; }

  // Eq. (1) orientation of a vector (Table 1, LC2): the roll and pitch that turn the tool z-axis
  // onto n at the given yaw, on the branch with |pitch| <= pi/2 (the one PoseVector reports).
  static Eigen::Vector2d OrientationOfVector(const Eigen::Vector3d& n, double yaw);
  // The same from the cosine and sine of the yaw (the kinematics has them without trigonometry).
  static Eigen::Vector2d OrientationOfVector(const Eigen::Vector3d& n, double cos_yaw, double sin_yaw);

 private:
  bool Hold(HoldReason reason, ControllerOutput* out);
  void ApplyLimitsAndIntegrate(const JointVector& x, ControllerOutput* out);
  template <int N>
  void LimitAndIntegrate(const JointVector& x, ControllerOutput* out);
  void FilterOrientation(const Eigen::Vector2d& o_ref_raw, LevelTerms* terms);
  struct StackInputs {
    LevelTerms* terms;
    kinematics::Vector6 bias;
    double n_Jv_qdot;
    Eigen::Vector3d n;
    double lambda;
    bool reaching_law;
    double Ts;
  };
  // The priority levels below the level terms, on fixed-size matrices of N joints.
  template <int N>
  void SolveStack(const StackInputs& inputs, const ControllerInput& in, ControllerOutput* out, JointVector* x);

  kinematics::Chain chain_;
  ControllerParams params_;
  int n_ = 0;
  double inv_Ts_ = 100.0;  // 1 / Ts, taken once: the limits layer multiplies instead of dividing
  JointVector accel_limits_, lower_, upper_, velocity_limits_, mid_;
  JointVector brake_distance_;  // rad: nearer a position limit than this, the braking speed binds
  kinematics::KinematicState kin_;

  // the integrator of Table 1 (LC25-26)
  JointVector q_c_, q_dot_c_;
  bool started_ = false;
  // previous values for the finite differences (LC28-31)
  Eigen::Vector2d o_ref_prev_ = Eigen::Vector2d::Zero(), o_ref_dot_prev_ = Eigen::Vector2d::Zero();
  Eigen::Vector3d p_ref_prev_ = Eigen::Vector3d::Zero(), p_ref_dot_prev_ = Eigen::Vector3d::Zero();
  int history_ = 0;  // how many previous samples the differences have
  // the reference filter of fix (a)
  Eigen::Vector2d o_filter_ = Eigen::Vector2d::Zero(), o_filter_dot_ = Eigen::Vector2d::Zero();
  bool filter_started_ = false;
  double yaw_hold_ = 0.0;
  bool resume_pending_ = false;  // after a hold: take the yaw to hold anew
};

}  // namespace avt::control
