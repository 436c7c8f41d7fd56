#include "avt/kinematics/chain.h"

#include <cassert>
#include <cmath>

#include "avt/kinematics/rpy.h"

namespace avt::kinematics {

namespace {

bool AllFinite(const JointVector& v) { return v.allFinite(); }

Eigen::Isometry3d JointMotion(const Joint& joint, double q) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  if (joint.type == JointType::kPrismatic) {
    X.translation() = joint.axis_J * q;
  } else {
    X.linear() = Eigen::AngleAxisd(q, joint.axis_J).toRotationMatrix();
  }
  return X;
}

}  // namespace

const char* StatusName(Status status) {
  switch (status) {
    case Status::kOk: return "ok";
    case Status::kWrongSize: return "wrong joint vector size";
    case Status::kNotFinite: return "input not finite";
    case Status::kRepresentationSingular: return "roll/pitch/yaw singular (pitch = +-90 deg)";
  }
  return "unknown";
}

JointVector Chain::lower_limits() const {
  JointVector v(num_joints_);
  for (int i = 0; i < num_joints_; ++i) v[i] = joint(i).lower;
  return v;
}

JointVector Chain::upper_limits() const {
  JointVector v(num_joints_);
  for (int i = 0; i < num_joints_; ++i) v[i] = joint(i).upper;
  return v;
}

JointVector Chain::velocity_limits() const {
  JointVector v(num_joints_);
  for (int i = 0; i < num_joints_; ++i) v[i] = joint(i).velocity;
  return v;
}

bool Chain::WithinPositionLimits(const JointVector& q, double tolerance) const {
  if (q.size() != num_joints_) return false;
  for (int i = 0; i < num_joints_; ++i) {
    if (!(q[i] >= joint(i).lower - tolerance && q[i] <= joint(i).upper + tolerance)) return false;
  }
  return true;
}

void Chain::JointFrames(const JointVector& q, std::array<Eigen::Vector3d, kMaxJoints>* origins,
                        std::array<Eigen::Vector3d, kMaxJoints>* axes,
                        Eigen::Isometry3d* X_BT) const {
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();
  for (int i = 0; i < num_joints_; ++i) {
    const Joint& j = joint(i);
    const Eigen::Isometry3d X_BJ = X_BL * j.X_PJ;
    (*origins)[static_cast<size_t>(i)] = X_BJ.translation();
    (*axes)[static_cast<size_t>(i)] = X_BJ.linear() * j.axis_J;
    X_BL = X_BJ * JointMotion(j, q[i]);
  }
  *X_BT = X_BL * X_LT_;
}

Eigen::Isometry3d Chain::ForwardKinematics(const JointVector& q) const {
  assert(q.size() == num_joints_);
  Eigen::Isometry3d X_BL = Eigen::Isometry3d::Identity();
  for (int i = 0; i < num_joints_; ++i) X_BL = X_BL * joint(i).X_PJ * JointMotion(joint(i), q[i]);
  return X_BL * X_LT_;
}

void Chain::LinkPoses(const JointVector& q, std::array<Eigen::Isometry3d, kMaxJoints>* X_BL) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < num_joints_; ++i) {
    X = X * joint(i).X_PJ * JointMotion(joint(i), q[i]);
    (*X_BL)[static_cast<size_t>(i)] = X;
  }
}

Status Chain::GeometricJacobian(const JointVector& q, Eigen::Isometry3d* X_BT, Jacobian* J) const {
  if (q.size() != num_joints_) return Status::kWrongSize;
  if (!AllFinite(q)) return Status::kNotFinite;
  std::array<Eigen::Vector3d, kMaxJoints> o, z;
  JointFrames(q, &o, &z, X_BT);
  const Eigen::Vector3d p_T = X_BT->translation();
  J->resize(6, num_joints_);
  for (int i = 0; i < num_joints_; ++i) {
    const auto k = static_cast<size_t>(i);
    if (joint(i).type == JointType::kPrismatic) {
      J->col(i) << z[k], Eigen::Vector3d::Zero();
    } else {
      J->col(i) << z[k].cross(p_T - o[k]), z[k];
    }
  }
  return Status::kOk;
}

Status Chain::GeometricBias(const JointVector& q, const JointVector& q_dot, Vector6* bias) const {
  if (q.size() != num_joints_ || q_dot.size() != num_joints_) return Status::kWrongSize;
  if (!AllFinite(q) || !AllFinite(q_dot)) return Status::kNotFinite;
  std::array<Eigen::Vector3d, kMaxJoints> o, z;
  Eigen::Isometry3d X_BT;
  JointFrames(q, &o, &z, &X_BT);
  const Eigen::Vector3d p_T = X_BT.translation();

  // Tip velocity first: every column derivative needs it.
  Eigen::Vector3d v_T = Eigen::Vector3d::Zero();
  for (int i = 0; i < num_joints_; ++i) {
    const auto k = static_cast<size_t>(i);
    v_T += (joint(i).type == JointType::kPrismatic ? z[k] : Eigen::Vector3d(z[k].cross(p_T - o[k]))) *
           q_dot[i];
  }

  // Recursion along the chain: w is the angular velocity of the body that carries joint i's
  // axis, v_o the velocity of joint i's origin o_i.
  Eigen::Vector3d w = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_o = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_lin = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_ang = Eigen::Vector3d::Zero();
  for (int i = 0; i < num_joints_; ++i) {
    const auto k = static_cast<size_t>(i);
    if (i > 0) {
      const auto kp = k - 1;
      v_o += w.cross(o[k] - o[kp]);
      if (joint(i - 1).type == JointType::kPrismatic) v_o += z[kp] * q_dot[i - 1];
    }
    const Eigen::Vector3d z_dot = w.cross(z[k]);
    if (joint(i).type == JointType::kPrismatic) {
      a_lin += z_dot * q_dot[i];
    } else {
      a_lin += (z_dot.cross(p_T - o[k]) + z[k].cross(v_T - v_o)) * q_dot[i];
      a_ang += z_dot * q_dot[i];
      w += z[k] * q_dot[i];
    }
  }
  *bias << a_lin, a_ang;
  return Status::kOk;
}

Status Chain::Evaluate(const JointVector& q, const JointVector& q_dot, KinematicState* s,
                       double min_cos_pitch) const {
  Status status = GeometricJacobian(q, &s->X_BT, &s->J_geometric);
  if (status != Status::kOk) return status;
  if (q_dot.size() != num_joints_) return Status::kWrongSize;
  if (!AllFinite(q_dot)) return Status::kNotFinite;
  Vector6 bias_geometric;
  status = GeometricBias(q, q_dot, &bias_geometric);
  if (status != Status::kOk) return status;

  s->p = PoseVector(s->X_BT);
  const Eigen::Vector3d rpy = s->p.tail<3>();
  if (std::abs(std::cos(rpy.y())) < min_cos_pitch) return Status::kRepresentationSingular;

  // Eq. (2): the angular rows map through E^-1, since w = E(rpy) * rpy_dot.
  const Eigen::Matrix3d E = RpyRateMatrix(rpy);
  const Eigen::Matrix3d E_inv = E.inverse();
  s->J.resize(6, num_joints_);
  s->J.topRows<3>() = s->J_geometric.topRows<3>();
  s->J.bottomRows<3>() = E_inv * s->J_geometric.bottomRows<3>();
  s->p_dot = s->J * q_dot;

  // Eq. (3): rpy_ddot = E^-1 (w_dot - E_dot rpy_dot), so the bias is E^-1 (a_ang - E_dot rpy_dot).
  const Eigen::Vector3d rpy_dot = s->p_dot.tail<3>();
  const Eigen::Matrix3d E_dot = RpyRateMatrixDerivative(rpy, rpy_dot);
  s->J_dot_q_dot.head<3>() = bias_geometric.head<3>();
  s->J_dot_q_dot.tail<3>() = E_inv * (bias_geometric.tail<3>() - E_dot * rpy_dot);
  return Status::kOk;
}

}  // namespace avt::kinematics
