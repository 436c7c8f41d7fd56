// The force the operator feels from the robot: Eq. (10) of the paper,
//
//     F_h = K_h e_h + D_h de_h + A_h dde_h,     e_h = p_tool - p_stylus   (virtual workspace, B)
//
// with diagonal K_h, D_h, A_h, applied only while the operator drives the robot (deadman held,
// robot following), saturated per axis at the device's force limit.
//
// Units. The paper gives K_h = 4.5, D_h = 0.1, A_h = 0.02 without units; we read them as per-cm
// gains: K_h = 4.5 N/cm = 450 N/m, D_h = 0.1 N s/cm = 10 N s/m, A_h = 0.02 N s^2/cm = 2 N s^2/m.
// Then a 1 cm lag of the tool saturates the Touch's 1 N, as the paper's Fig. 11 shows; read per m
// the force would stay under 0.05 N and nobody would feel it.
//
// Derivatives: de_h and dde_h come from the two ends separately, each at its own rate: the
// tool's velocity and acceleration from the robot side (measured joint rates through the
// Jacobian, sent with the tool position), the stylus's from the device at 1 kHz (its velocity
// low-pass filtered, its acceleration the filtered difference of that). Differencing e_h itself at
// 1 kHz would turn every 10 ms step of the tool position into a spike of A_h dde_h.
#pragma once

#include <Eigen/Core>

namespace avt::haptics {

struct FeedbackGains {
  Eigen::Vector3d K = Eigen::Vector3d::Constant(450.0);  // N/m
  Eigen::Vector3d D = Eigen::Vector3d::Constant(10.0);   // N s/m
  Eigen::Vector3d A = Eigen::Vector3d::Constant(2.0);    // N s^2/m
  Eigen::Vector3d max_force = Eigen::Vector3d::Constant(1.0);  // N, per axis (+-)
};

struct FeedbackForce {
  Eigen::Vector3d computed = Eigen::Vector3d::Zero();  // N: Eq. (10) before saturation
  Eigen::Vector3d applied = Eigen::Vector3d::Zero();   // N: saturated per axis
};

// Eq. (10) for one sample; allocates nothing. [rt]
FeedbackForce Eq10(const FeedbackGains& gains, const Eigen::Vector3d& e, const Eigen::Vector3d& e_dot,
                   const Eigen::Vector3d& e_ddot);

// Per-axis saturation at +-limit. [rt]
Eigen::Vector3d Saturate(const Eigen::Vector3d& f, const Eigen::Vector3d& limit);

// A first-order low-pass differentiator: the derivative of a sampled signal, filtered at
// cutoff_hz. [rt]
class FilteredDerivative {
 public:
  explicit FilteredDerivative(double cutoff_hz = 30.0) : cutoff_hz_(cutoff_hz) {}
  void Reset() { started_ = false; value_.setZero(); }
  const Eigen::Vector3d& Update(const Eigen::Vector3d& x, double dt);
  const Eigen::Vector3d& value() const { return value_; }

 private:
  double cutoff_hz_;
  bool started_ = false;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d value_ = Eigen::Vector3d::Zero();
};

}  // namespace avt::haptics
