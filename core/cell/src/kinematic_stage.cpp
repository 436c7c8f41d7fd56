#include "avt/cell/kinematic_stage.h"

#include <cmath>

namespace avt::cell {

KinematicStage::KinematicStage(const kinematics::Chain& chain, const kinematics::Chain* sensor)
    : chain_(chain), sensor_(sensor) {
  s_.joints = chain.num_joints();
  s_.q = kinematics::JointVector::Zero(s_.joints);
  s_.q_dot = kinematics::JointVector::Zero(s_.joints);
  s_.J = kinematics::Jacobian::Zero(6, s_.joints);
}

bool KinematicStage::Update(const avt_joint_state_t& state) {
  if (s_.valid && !(state.stamp_s > s_.stamp_s)) return false;
  for (int i = 0; i < s_.joints; ++i) {
    s_.q[i] = state.q[i];
    s_.q_dot[i] = state.q_dot[i];
  }
  chain_.GeometricJacobian(s_.q, &s_.X_BT, &s_.J);
  if (sensor_) s_.X_BS = sensor_->ForwardKinematics(s_.q);
  const Eigen::Vector3d v = s_.J.topRows<3>() * s_.q_dot;
  if (s_.valid) {
    const double h = state.stamp_s - s_.stamp_s;
    s_.tool_a += (1.0 - std::exp(-2.0 * M_PI * kAccelerationCutoffHz * h)) * ((v - s_.tool_v) / h - s_.tool_a);
  }
  s_.tool = s_.X_BT.translation();
  s_.tool_v = v;
  s_.stamp_s = state.stamp_s;
  s_.valid = true;
  return true;
}

}  // namespace avt::cell
