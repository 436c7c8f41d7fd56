#include "avt/kinematics/chain.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "avt/kinematics/rpy.h"

namespace avt::kinematics {

namespace {

bool AllFinite(const JointVector& v) { return v.allFinite(); }

// R * Rot(axis, q): a rotation about a coordinate axis of R's own frame only mixes two columns.
void RotateAboutJointAxis(const Joint& joint, double q, Eigen::Matrix3d* R) {
  if (joint.axis_index >= 0) {
    const double angle = joint.axis_sign * q;
    const double c = std::cos(angle), s = std::sin(angle);
    const int a = (joint.axis_index + 1) % 3, b = (joint.axis_index + 2) % 3;
    const Eigen::Vector3d col_a = R->col(a);
    R->col(a) = c * col_a + s * R->col(b);
    R->col(b) = c * R->col(b) - s * col_a;
  } else {
    *R = *R * Eigen::AngleAxisd(q, joint.axis_J).toRotationMatrix();
  }
}

}  // namespace

struct Chain::Frames {
  std::array<Eigen::Vector3d, kMaxJoints> origin;  // o_i in B
  std::array<Eigen::Vector3d, kMaxJoints> axis;    // z_i in B
  Eigen::Matrix3d R_BT;
  Eigen::Vector3d p_BT;
};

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

void Chain::ComputeFrames(const JointVector& q, Frames* f) const {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < num_joints_; ++i) {
    const Joint& j = joint(i);
    const auto k = static_cast<size_t>(i);
    p += R * j.X_PJ.translation();
    R = R * j.X_PJ.linear();
    f->origin[k] = p;
    f->axis[k] = R * j.axis_J;
    if (j.type == JointType::kPrismatic) {
      p += f->axis[k] * q[i];
    } else {
      RotateAboutJointAxis(j, q[i], &R);
    }
  }
  f->p_BT = p + R * X_LT_.translation();
  f->R_BT = R * X_LT_.linear();
}

Eigen::Isometry3d Chain::ForwardKinematics(const JointVector& q) const {
  assert(q.size() == num_joints_);
  Frames f;
  ComputeFrames(q, &f);
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = f.R_BT;
  X.translation() = f.p_BT;
  return X;
}

void Chain::LinkPoses(const JointVector& q, std::array<Eigen::Isometry3d, kMaxJoints>* X_BL) const {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int i = 0; i < num_joints_; ++i) {
    const Joint& j = joint(i);
    X = X * j.X_PJ;
    if (j.type == JointType::kPrismatic) {
      X.translation() += X.linear() * j.axis_J * q[i];
    } else {
      Eigen::Matrix3d R = X.linear();
      RotateAboutJointAxis(j, q[i], &R);
      X.linear() = R;
    }
    (*X_BL)[static_cast<size_t>(i)] = X;
  }
}

void Chain::FillJacobian(const Frames& f, Jacobian* J) const {
  J->resize(6, num_joints_);
  for (int i = 0; i < num_joints_; ++i) {
    const auto k = static_cast<size_t>(i);
    if (joint(i).type == JointType::kPrismatic) {
      J->col(i) << f.axis[k], Eigen::Vector3d::Zero();
    } else {
      J->col(i) << f.axis[k].cross(f.p_BT - f.origin[k]), f.axis[k];
    }
  }
}

Status Chain::GeometricJacobian(const JointVector& q, Eigen::Isometry3d* X_BT, Jacobian* J) const {
  if (q.size() != num_joints_) return Status::kWrongSize;
  if (!AllFinite(q)) return Status::kNotFinite;
  Frames f;
  ComputeFrames(q, &f);
  FillJacobian(f, J);
  X_BT->setIdentity();
  X_BT->linear() = f.R_BT;
  X_BT->translation() = f.p_BT;
  return Status::kOk;
}

Status Chain::GeometricBias(const JointVector& q, const JointVector& q_dot, Vector6* bias) const {
  if (q.size() != num_joints_ || q_dot.size() != num_joints_) return Status::kWrongSize;
  if (!AllFinite(q) || !AllFinite(q_dot)) return Status::kNotFinite;
  Frames f;
  ComputeFrames(q, &f);
  FillBias(f, q_dot, bias);
  return Status::kOk;
}

void Chain::FillBias(const Frames& f, const JointVector& q_dot, Vector6* bias) const {
  const auto& o = f.origin;
  const auto& z = f.axis;
  const Eigen::Vector3d& p_T = f.p_BT;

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
}

Status Chain::Evaluate(const JointVector& q, const JointVector& q_dot, KinematicState* s,
                       double min_cos_pitch) const {
  if (q.size() != num_joints_ || q_dot.size() != num_joints_) return Status::kWrongSize;
  if (!AllFinite(q) || !AllFinite(q_dot)) return Status::kNotFinite;
  Frames f;
  ComputeFrames(q, &f);
  FillJacobian(f, &s->J_geometric);
  Vector6 bias_geometric;
  FillBias(f, q_dot, &bias_geometric);
  s->X_BT.setIdentity();
  s->X_BT.linear() = f.R_BT;
  s->X_BT.translation() = f.p_BT;

  s->p.head<3>() = f.p_BT;
  s->p.tail<3>() = RpyFromRotation(f.R_BT);
  // cos/sin of pitch and yaw straight from R (pitch in [-pi/2, pi/2]: cos >= 0): no trigonometry
  const Eigen::Matrix3d& R = f.R_BT;
  const double cb = std::hypot(R(0, 0), R(1, 0));
  if (cb < min_cos_pitch) return Status::kRepresentationSingular;
  const double sb = -R(2, 0), cg = R(0, 0) / cb, sg = R(1, 0) / cb;

  // Eq. (2): the angular rows map through E^-1, since w = E(rpy) rpy_dot. E^-1 in closed form.
  Eigen::Matrix3d E_inv;
  E_inv << cg / cb, sg / cb, 0.0,
           -sg,     cg,      0.0,
           cg * sb / cb, sg * sb / cb, 1.0;
  s->J.resize(6, num_joints_);
  s->J.topRows<3>() = s->J_geometric.topRows<3>();
  s->J.bottomRows<3>().noalias() = E_inv * s->J_geometric.bottomRows<3>();
  s->p_dot.noalias() = s->J * q_dot;

  // Eq. (3): rpy_ddot = E^-1 (w_dot - E_dot rpy_dot), so the bias is E^-1 (a_ang - E_dot rpy_dot).
  const Eigen::Vector3d rpy_dot = s->p_dot.tail<3>();
  const double db = rpy_dot.y(), dg = rpy_dot.z();
  Eigen::Matrix3d E_dot;  // RpyRateMatrixDerivative with the cosines and sines above
  E_dot << -sg * cb * dg - cg * sb * db, -cg * dg, 0.0,
            cg * cb * dg - sg * sb * db, -sg * dg, 0.0,
           -cb * db,                      0.0,     0.0;
  s->J_dot_q_dot.head<3>() = bias_geometric.head<3>();
  s->J_dot_q_dot.tail<3>() = E_inv * (bias_geometric.tail<3>() - E_dot * rpy_dot);
  return Status::kOk;
}

double Chain::ToolAxisAngle(const JointVector& q) const {
  Eigen::Isometry3d X_BT;
  Jacobian J(6, num_joints_);
  GeometricJacobian(q, &X_BT, &J);
  const Eigen::Vector3d w = J.block<3, 1>(3, num_joints_ - 1);
  if (w.norm() < 1e-12) return std::numeric_limits<double>::quiet_NaN();
  const double c = std::min(1.0, std::abs(X_BT.linear().col(2).dot(w.normalized())));
  return std::acos(c);
}

}  // namespace avt::kinematics
