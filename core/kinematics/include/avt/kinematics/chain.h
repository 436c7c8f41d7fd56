// A serial kinematic chain read from a URDF: forward kinematics and Jacobians (paper Section 2.2).
//
// Frames: B is the chain's base link, T its tip (tool) link. Poses are named X_AB (pose of B in
// A); Jacobians map joint velocities to the spatial velocity [v; w] of T's origin, both expressed
// in B. Units are SI: m, rad, m/s, rad/s.
//
// Every evaluation function works on fixed-capacity Eigen types (at most kMaxJoints columns, no
// heap) and neither allocates nor throws, so it may run on the control loop. Loading throws
// avt::ConfigError naming the URDF file and what is wrong with it.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace avt::kinematics {

inline constexpr int kMaxJoints = 7;

using JointVector = Eigen::Matrix<double, Eigen::Dynamic, 1, Eigen::ColMajor, kMaxJoints, 1>;
using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::ColMajor, 6, kMaxJoints>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

// Return codes of the real-time functions; negative values are errors.
enum class Status : int {
  kOk = 0,
  kWrongSize = -1,               // a joint vector does not have num_joints() entries
  kNotFinite = -2,               // an input holds NaN or Inf
  kRepresentationSingular = -3,  // |cos(pitch)| below threshold: Eq. (2) has no analytic Jacobian
};

const char* StatusName(Status status);

enum class JointType : uint8_t { kRevolute, kContinuous, kPrismatic };

struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  // Pose of this joint's frame J (before it moves) in the frame of the previous moving joint's
  // child link (or B for the first joint); fixed joints in between are folded in.
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();  // unit axis in J
  double lower = 0.0;     // rad or m; -inf for a continuous joint
  double upper = 0.0;     // rad or m; +inf for a continuous joint
  double velocity = 0.0;  // rad/s or m/s, > 0
  double effort = 0.0;    // N*m or N, as written in the URDF (not used by the kinematics)
  // 0, 1, 2 when axis_J is +-x, +-y, +-z (the common case, which has a cheaper rotation); -1 else
  int8_t axis_index = -1;
  double axis_sign = 1.0;
  // X_PJ's rotation is exactly the identity (rpy="0 0 0", most industrial URDFs): the kinematics
  // skips its product
  bool origin_rotation_identity = false;
  // X_PJ's translation lies along this coordinate axis of P (0, 1, 2; or is zero: 0), as every
  // joint origin of the KR6 URDF does: the kinematics adds one column of R times it instead of
  // the product of R and the whole vector; -1 else
  int8_t translation_axis = -1;
};

// Everything the controller needs from the kinematics in one pass (Eqs. (1)-(3)).
struct KinematicState {
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();
  Vector6 p = Vector6::Zero();          // Eq. (1): [x y z roll pitch yaw]
  Jacobian J_geometric;                 // [v; w] of T in B
  Jacobian J;                           // Eq. (2): d p / d q (analytic)
  Vector6 p_dot = Vector6::Zero();      // Eq. (2): J q_dot
  Vector6 J_dot_q_dot = Vector6::Zero();  // Eq. (3): the bias so that p_ddot = J q_ddot + this
  double cos_yaw = 1.0, sin_yaw = 0.0;    // of p[5], read from X_BT's rotation (no trigonometry)
};

class Chain {
 public:
  // Loads the chain from `base_link` to `tip_link`. `expected_joints` > 0 requires exactly that
  // many moving joints. Throws avt::ConfigError naming the file and the problem.
  static Chain FromUrdfFile(const std::filesystem::path& urdf, const std::string& base_link,
                            const std::string& tip_link, int expected_joints = 0);
  // The same from URDF text; `source_name` stands for the file in messages.
  static Chain FromUrdfString(std::string_view xml, const std::string& source_name,
                              const std::string& base_link, const std::string& tip_link,
                              int expected_joints = 0);

  int num_joints() const { return num_joints_; }
  const Joint& joint(int i) const { return joints_[static_cast<size_t>(i)]; }
  const std::string& base_link() const { return base_link_; }
  const std::string& tip_link() const { return tip_link_; }
  const std::string& source() const { return source_; }
  // Pose of T in the last moving joint's child link.
  const Eigen::Isometry3d& X_LT() const { return X_LT_; }

  JointVector lower_limits() const;
  JointVector upper_limits() const;
  JointVector velocity_limits() const;
  // True when every q_i lies within [lower - tolerance, upper + tolerance].
  bool WithinPositionLimits(const JointVector& q, double tolerance = 0.0) const;

  // X_BT. `q` must have num_joints() entries (checked by assertion only).
  Eigen::Isometry3d ForwardKinematics(const JointVector& q) const;

  // X_BT and the geometric Jacobian [v; w] of T's origin, in B.
  Status GeometricJacobian(const JointVector& q, Eigen::Isometry3d* X_BT, Jacobian* J) const;

  // J_dot * q_dot of the geometric Jacobian: the spatial acceleration of T at q_ddot = 0.
  Status GeometricBias(const JointVector& q, const JointVector& q_dot, Vector6* bias) const;

  // Whether Evaluate computes Eq. (3)'s bias J_dot q_dot (a quarter of the pass; Table 1 does
  // not use it: the controller's paper_exact mode skips it).
  enum class Bias : uint8_t { kCompute, kSkip };
  // Evaluate's default bound on |cos(pitch)|
  static constexpr double kMinCosPitch = 1e-6;

  // Eqs. (1)-(3) in one pass. Returns kRepresentationSingular (and fills the geometric parts)
  // when |cos(pitch)| < min_cos_pitch. With Bias::kSkip, state->J_dot_q_dot is zero.
  Status Evaluate(const JointVector& q, const JointVector& q_dot, KinematicState* state,
                  double min_cos_pitch = kMinCosPitch, Bias bias = Bias::kCompute) const;

  // The angle (rad, 0 to pi/2) between the tool frame's z axis and the last moving joint's axis
  // at q, either sign of the axis. The controller keeps the tool's z axis along the surface
  // normal (Eq. (1)): for a wrist it is the approach axis, along the last joint's axis, and a
  // large angle says the tip link's frame has another axis out of the tool (ROS-Industrial's
  // `flange` points x out; its `tool0` z). NaN when the last joint is prismatic (no axis to
  // compare).
  double ToolAxisAngle(const JointVector& q) const;

  // The poses X_BL of the child link of every moving joint (index i for joint i), for drawing.
  void LinkPoses(const JointVector& q, std::array<Eigen::Isometry3d, kMaxJoints>* X_BL) const;

 private:
  friend class UrdfChainBuilder;
  Chain() = default;

  struct Frames;
  // Computes the joint origins o_i and axes z_i in B, and X_BT: the one pass every function shares.
  // N > 0: the chain has exactly N joints (the loops unrolled: 6 and 7); N = 0: num_joints_.
  template <int N>
  void ComputeFrames(const JointVector& q, Frames* frames) const;
  template <int N>
  void FillJacobian(const Frames& frames, Jacobian* J) const;
  // needs the geometric Jacobian of the same frames (its linear rows give the tip's velocity)
  template <int N>
  void FillBias(const Frames& frames, const Jacobian& J, const JointVector& q_dot, Vector6* bias) const;
  template <int N>
  Status EvaluateN(const JointVector& q, const JointVector& q_dot, KinematicState* state,
                   double min_cos_pitch, Bias bias) const;

  std::array<Joint, kMaxJoints> joints_{};
  int num_joints_ = 0;
  Eigen::Isometry3d X_LT_ = Eigen::Isometry3d::Identity();
  std::string base_link_;
  std::string tip_link_;
  std::string source_;
};

}  // namespace avt::kinematics
