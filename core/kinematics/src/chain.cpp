#include "avt/kinematics/chain.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

#include "avt/base/trig.h"
#include "avt/kinematics/rpy.h"

namespace avt::kinematics {

namespace {

bool AllFinite(const JointVector& v) { return v.allFinite(); }

// A 3-vector of plain doubles for the bias recursion: its cross products and sums compile to
// straight-line scalar code where Eigen's 3-vector expressions left loops and temporaries
// (callgrind: the recursion took ~1100 instructions a period for 6 joints with Eigen::Vector3d)
struct V3 {
  double x, y, z;
  static V3 Of(const double* p) { return {p[0], p[1], p[2]}; }
  V3 operator+(const V3& o) const { return {x + o.x, y + o.y, z + o.z}; }
  V3 operator-(const V3& o) const { return {x - o.x, y - o.y, z - o.z}; }
  V3 operator*(double s) const { return {x * s, y * s, z * s}; }
};
V3 Cross(const V3& a, const V3& b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

// R * Rot(axis, q), with s, c = sin q, cos q: a rotation about a coordinate axis of R's own frame
// only mixes two columns.
inline __attribute__((always_inline)) void RotateAboutJointAxis(const Joint& joint, double q, double s, double c,
                                                                Eigen::Matrix3d* R) {
  if (joint.axis_index >= 0) {
    s *= joint.axis_sign;  // sin(sign q) = sign sin(q), cos(sign q) = cos(q)
    static constexpr int kNext[3] = {1, 2, 0}, kAfter[3] = {2, 0, 1};
    const int a = kNext[joint.axis_index], b = kAfter[joint.axis_index];
    const Eigen::Vector3d col_a = R->col(a);
    R->col(a) = c * col_a + s * R->col(b);
    R->col(b) = c * R->col(b) - s * col_a;
  } else {
    *R = *R * Eigen::AngleAxisd(q, joint.axis_J).toRotationMatrix();
  }
}

void RotateAboutJointAxis(const Joint& joint, double q, Eigen::Matrix3d* R) {
  double s = 0.0, c = 1.0;
  SinCos(q, &s, &c);
  RotateAboutJointAxis(joint, q, s, c, R);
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

template <int N>
void Chain::ComputeFrames(const JointVector& q, Frames* f) const {
  const int n = N > 0 ? N : num_joints_;
  // every joint's sine and cosine in one pass (a prismatic joint's are not used)
  std::array<double, kMaxJoints> sin_q, cos_q;
  SinCosMany(q.data(), n, sin_q.data(), cos_q.data());
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const Joint& j = joints_[static_cast<size_t>(i)];
    const auto k = static_cast<size_t>(i);
    if (j.translation_axis >= 0) {
      p += R.col(j.translation_axis) * j.X_PJ.translation()[j.translation_axis];
    } else {
      p += R * j.X_PJ.translation();
    }
    if (!j.origin_rotation_identity) R = R * j.X_PJ.linear();
    f->origin[k] = p;
    if (j.axis_index >= 0) {
      f->axis[k] = j.axis_sign * R.col(j.axis_index);
    } else {
      f->axis[k] = R * j.axis_J;
    }
    if (j.type == JointType::kPrismatic) {
      p += f->axis[k] * q[i];
    } else {
      RotateAboutJointAxis(j, q[i], sin_q[k], cos_q[k], &R);
    }
  }
  f->p_BT = p + R * X_LT_.translation();
  f->R_BT = R * X_LT_.linear();
}

Eigen::Isometry3d Chain::ForwardKinematics(const JointVector& q) const {
  assert(q.size() == num_joints_);
  Frames f;
  ComputeFrames<0>(q, &f);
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

template <int N>
void Chain::FillJacobian(const Frames& f, Jacobian* J) const {
  const int n = N > 0 ? N : num_joints_;
  J->resize(6, n);
  double* col = J->data();  // column-major: column i is [v_i; w_i]
  for (int i = 0; i < n; ++i, col += 6) {
    const auto k = static_cast<size_t>(i);
    const Eigen::Vector3d& z = f.axis[k];
    if (joint(i).type == JointType::kPrismatic) {
      col[0] = z.x(), col[1] = z.y(), col[2] = z.z(), col[3] = col[4] = col[5] = 0.0;
    } else {
      const Eigen::Vector3d r = f.p_BT - f.origin[k];
      col[0] = z.y() * r.z() - z.z() * r.y();
      col[1] = z.z() * r.x() - z.x() * r.z();
      col[2] = z.x() * r.y() - z.y() * r.x();
      col[3] = z.x(), col[4] = z.y(), col[5] = z.z();
    }
  }
}

Status Chain::GeometricJacobian(const JointVector& q, Eigen::Isometry3d* X_BT, Jacobian* J) const {
  if (q.size() != num_joints_) return Status::kWrongSize;
  if (!AllFinite(q)) return Status::kNotFinite;
  Frames f;
  ComputeFrames<0>(q, &f);
  FillJacobian<0>(f, J);
  X_BT->setIdentity();
  X_BT->linear() = f.R_BT;
  X_BT->translation() = f.p_BT;
  return Status::kOk;
}

Status Chain::GeometricBias(const JointVector& q, const JointVector& q_dot, Vector6* bias) const {
  if (q.size() != num_joints_ || q_dot.size() != num_joints_) return Status::kWrongSize;
  if (!AllFinite(q) || !AllFinite(q_dot)) return Status::kNotFinite;
  Frames f;
  ComputeFrames<0>(q, &f);
  Jacobian J;
  FillJacobian<0>(f, &J);
  FillBias<0>(f, J, q_dot, bias);
  return Status::kOk;
}

template <int N>
void Chain::FillBias(const Frames& f, const Jacobian& J, const JointVector& q_dot, Vector6* bias) const {
  const int n = N > 0 ? N : num_joints_;
  // Tip velocity first: every column derivative needs it (the geometric Jacobian's linear rows).
  V3 v_T{0.0, 0.0, 0.0};
  for (int i = 0; i < n; ++i) v_T = v_T + V3::Of(J.col(i).data()) * q_dot[i];
  const V3 p_T = V3::Of(f.p_BT.data());

  // Recursion along the chain: w is the angular velocity of the body that carries joint i's
  // axis, v_o the velocity of joint i's origin o_i.
  V3 w{0.0, 0.0, 0.0}, v_o{0.0, 0.0, 0.0}, a_lin{0.0, 0.0, 0.0}, a_ang{0.0, 0.0, 0.0};
  V3 o_prev{0.0, 0.0, 0.0};
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const V3 o = V3::Of(f.origin[k].data()), z = V3::Of(f.axis[k].data());
    const double qd = q_dot[i];
    if (i > 0) {
      v_o = v_o + Cross(w, o - o_prev);
      if (joint(i - 1).type == JointType::kPrismatic) v_o = v_o + V3::Of(f.axis[k - 1].data()) * q_dot[i - 1];
    }
    const V3 z_dot = Cross(w, z);
    if (joint(i).type == JointType::kPrismatic) {
      a_lin = a_lin + z_dot * qd;
    } else {
      a_lin = a_lin + (Cross(z_dot, p_T - o) + Cross(z, v_T - v_o)) * qd;
      a_ang = a_ang + z_dot * qd;
      w = w + z * qd;
    }
    o_prev = o;
  }
  *bias << a_lin.x, a_lin.y, a_lin.z, a_ang.x, a_ang.y, a_ang.z;
}

Status Chain::Evaluate(const JointVector& q, const JointVector& q_dot, KinematicState* s,
                       double min_cos_pitch, Bias bias) const {
  if (q.size() != num_joints_ || q_dot.size() != num_joints_) return Status::kWrongSize;
  if (!AllFinite(q) || !AllFinite(q_dot)) return Status::kNotFinite;
  switch (num_joints_) {
    case 6: return EvaluateN<6>(q, q_dot, s, min_cos_pitch, bias);
    case 7: return EvaluateN<7>(q, q_dot, s, min_cos_pitch, bias);
    default: return EvaluateN<0>(q, q_dot, s, min_cos_pitch, bias);
  }
}

template <int N>
Status Chain::EvaluateN(const JointVector& q, const JointVector& q_dot, KinematicState* s,
                        double min_cos_pitch, Bias bias) const {
  Frames f;
  ComputeFrames<N>(q, &f);
  FillJacobian<N>(f, &s->J_geometric);
  Vector6 bias_geometric = Vector6::Zero();
  if (bias == Bias::kCompute) FillBias<N>(f, s->J_geometric, q_dot, &bias_geometric);
  s->X_BT.setIdentity();
  s->X_BT.linear() = f.R_BT;
  s->X_BT.translation() = f.p_BT;

  // Eq. (1): roll, pitch, yaw of R = Rz(yaw) Ry(pitch) Rx(roll), as RpyFromRotation, with the
  // cosine of pitch (>= 0 on the branch |pitch| <= pi/2) computed once for the angle, the test
  // and E^-1 below. R's columns are unit vectors: no over- or underflow for hypot to guard.
  const Eigen::Matrix3d& R = f.R_BT;
  const double cb = std::sqrt(R(0, 0) * R(0, 0) + R(1, 0) * R(1, 0));
  s->p.head<3>() = f.p_BT;
  const double inv_cb = 1.0 / cb;  // one division for the yaw's cosine and sine and E^-1
  if (cb > 1e-9) {
    s->p.tail<3>() << Atan2(R(2, 1), R(2, 2)), Atan2(-R(2, 0), cb), Atan2(R(1, 0), R(0, 0));
    s->cos_yaw = R(0, 0) * inv_cb;
    s->sin_yaw = R(1, 0) * inv_cb;
  } else {
    s->p.tail<3>() = RpyFromRotation(R);
    s->cos_yaw = std::cos(s->p[5]);
    s->sin_yaw = std::sin(s->p[5]);
  }
  // cos/sin of pitch and yaw straight from R: no trigonometry
  if (cb < min_cos_pitch) return Status::kRepresentationSingular;
  const double sb = -R(2, 0), cg = s->cos_yaw, sg = s->sin_yaw;

  // Eq. (2): the angular rows map through E^-1, since w = E(rpy) rpy_dot. E^-1 in closed form,
  //   [ cg / cb     sg / cb     0 ]
  //   [ -sg         cg          0 ]
  //   [ cg sb / cb  sg sb / cb  1 ],
  // applied row by row (its third row is sb times the first plus w_z), column by column of the
  // geometric Jacobian, with p_dot = J q_dot summed in the same pass.
  const double cg_cb = cg * inv_cb, sg_cb = sg * inv_cb;
  auto e_inv = [&](double w0, double w1, double w2, double* out) {
    const double roll = cg_cb * w0 + sg_cb * w1;
    out[0] = roll;
    out[1] = cg * w1 - sg * w0;
    out[2] = sb * roll + w2;
  };
  const int n = N > 0 ? N : num_joints_;
  s->J.resize(6, n);
  const double* g = s->J_geometric.data();
  double* a = s->J.data();
  // p_dot summed from the values in registers: reading the column back from J (two 8-byte stores,
  // then a 16-byte load) stalls on store forwarding (perf: the pass's most expensive instructions)
  Eigen::Vector3d v = Eigen::Vector3d::Zero(), rpy = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i, g += 6, a += 6) {
    const Eigen::Vector3d w(g[3], g[4], g[5]);
    a[0] = g[0], a[1] = g[1], a[2] = g[2];
    // e_inv written out: calling it (returning the column) measured 3-5 % slower on the bench
    const double roll = cg_cb * w.x() + sg_cb * w.y();
    const Eigen::Vector3d column(roll, cg * w.y() - sg * w.x(), sb * roll + w.z());
    a[3] = column.x(), a[4] = column.y(), a[5] = column.z();
    v += Eigen::Map<const Eigen::Vector3d>(g) * q_dot[i];
    rpy += column * q_dot[i];
  }
  s->p_dot << v, rpy;

  if (bias == Bias::kSkip) {
    s->J_dot_q_dot.setZero();
    return Status::kOk;
  }
  // Eq. (3): rpy_ddot = E^-1 (w_dot - E_dot rpy_dot), so the bias is E^-1 (a_ang - E_dot rpy_dot).
  const Eigen::Vector3d rpy_dot = s->p_dot.tail<3>();
  const double db = rpy_dot.y(), dg = rpy_dot.z();
  Eigen::Matrix3d E_dot;  // RpyRateMatrixDerivative with the cosines and sines above
  E_dot << -sg * cb * dg - cg * sb * db, -cg * dg, 0.0,
            cg * cb * dg - sg * sb * db, -sg * dg, 0.0,
           -cb * db,                      0.0,     0.0;
  s->J_dot_q_dot.head<3>() = bias_geometric.head<3>();
  const Eigen::Vector3d w_dot = bias_geometric.tail<3>() - E_dot * rpy_dot;
  e_inv(w_dot.x(), w_dot.y(), w_dot.z(), s->J_dot_q_dot.data() + 3);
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
