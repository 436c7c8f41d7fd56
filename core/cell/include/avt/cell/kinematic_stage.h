// Stage 1 of the period: the robot's state, once per new state, as everything after it needs it —
// the tool pose X_BT and the geometric Jacobian at the measured joints, the tool's velocity J q_dot,
// its acceleration (filtered), and the F/T sensor's pose X_BS. Computed once and passed on: no
// later stage runs forward kinematics. Allocates nothing after construction.
#pragma once

#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avt/abi/ext/robot.h"
#include "avt/kinematics/chain.h"

namespace avt::cell {

struct KinematicSnapshot {
  bool valid = false;                 // a robot state has arrived
  double stamp_s = -1.0;              // s, when the robot measured it
  int joints = 0;
  kinematics::JointVector q, q_dot;   // rad, rad/s
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity();  // the tool (the cell's tip_link)
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();  // the F/T sensor (identity without [tool])
  kinematics::Jacobian J;             // geometric [v; w] of T's origin, in B
  Eigen::Vector3d tool = Eigen::Vector3d::Zero();    // m, B: X_BT's origin
  Eigen::Vector3d tool_v = Eigen::Vector3d::Zero();  // m/s: J_v q_dot
  Eigen::Vector3d tool_a = Eigen::Vector3d::Zero();  // m/s^2: d/dt of tool_v, low-passed at 10 Hz
};

class KinematicStage {
 public:
  static constexpr double kAccelerationCutoffHz = 10.0;

  // `sensor`: the chain from the base to the F/T sensor's link (null without a [tool]).
  KinematicStage(const kinematics::Chain& chain, const kinematics::Chain* sensor);

  // A state read this period (finite and valid, joint count checked by the caller): true when it is
  // a new one (a later stamp) and the snapshot moved. The same stamp twice is the same state.
  bool Update(const avt_joint_state_t& state);
  const KinematicSnapshot& snapshot() const { return s_; }

 private:
  const kinematics::Chain& chain_;
  const kinematics::Chain* sensor_;
  KinematicSnapshot s_;
};

}  // namespace avt::cell
