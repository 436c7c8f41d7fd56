// The force the operator feels from the robot: Eq. (10) of the paper,
//
//     F_h = K_h e_h + D_h de_h + A_h dde_h,     e_h = p_tool - p_stylus
//
// with diagonal K_h, D_h, A_h, applied only while the operator drives the robot (deadman held,
// robot following), saturated per axis at the device's force limit.
//
// Where e_h is measured. The paper takes it "in the virtual workspace". With a motion scale s
// between the stylus and the robot (the Touch's 16 cm cover a 0.9 m door at s = 4; the zoom
// changes s) the same lag of the tool is s times smaller at the stylus. We measure e_h at the
// stylus's scale — the tool mapped back into the device frame, e_h = M^-1(p_tool) - p_stylus — so
// that K_h, D_h, A_h are exactly the impedance the device renders, whatever the zoom: measured in
// B they would become s K_h, s D_h, s A_h at the stylus (1800 N/m at s = 4, beyond the Touch's
// 1020 N/m, and in the cell run the stylus then chattered at its 1 N limit on every axis).
//
// Units. The paper gives K_h = 4.5, D_h = 0.1, A_h = 0.02 without units. We read K_h and D_h per
// cm: K_h = 4.5 N/cm = 450 N/m, D_h = 0.1 N s/cm = 10 N s/m. Then a 1 cm lag of the stylus
// saturates the Touch's 1 N, as the paper's Fig. 11 shows; read per m the force would stay under
// 0.05 N and nobody would feel it. A_h read per cm would be 2 N s^2/m: 2 kg of inertia on a stylus
// of 45 g, driven by the tool's acceleration, which responds to the stylus through the controller
// within 10 ms. Measured in the simulated cell (tests/app/test_scenarios.cpp): with 2 N s^2/m the
// device sat at its 1 N limit 60 % of experiment 1 and shook the tool into the door; with the
// paper's 0.02 read per m (N s^2/m) it saturates only in the fast moves. So the default A_h is
// 0.02 N s^2/m: the one unit choice we could not make consistent, stated in docs/SAFETY.md.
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
  Eigen::Vector3d A = Eigen::Vector3d::Constant(0.02);   // N s^2/m (see above)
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
