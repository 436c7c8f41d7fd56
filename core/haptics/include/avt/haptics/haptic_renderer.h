// What the haptic loop computes every millisecond: the stylus mapped into the robot workspace, the
// force of Eq. (10) between it and the remote tool, the virtual workpiece's wall, the passivity
// controller, and the device's saturation.
//
//   stylus (D) --mapping--> stylus (B) ----------------------------> the supervisor / controller
//        |                         e_h = M^-1(tool) - stylus   (tool from the robot site, late)
//        +------------------------> Eq. (10) at the stylus's scale --> coupling (D) --+
//        |                      +--> god-object proxy --> wall spring (D) ---+--> passivity --> saturate --> device
//
// The tool arrives at the control rate (100 Hz) and late (the link); between samples it is
// extrapolated with its velocity for at most max_extrapolation. Tick() allocates nothing. [rt]
#pragma once

#include <Eigen/Core>

#include "avt/geometry/mesh_distance.h"
#include "avt/haptics/feedback.h"
#include "avt/haptics/mapping.h"
#include "avt/haptics/passivity.h"
#include "avt/haptics/proxy.h"

namespace avt::haptics {

struct HapticRendererParams {
  FeedbackGains gains;                 // Eq. (10) (max_force: the device's limit, per axis)
  double wall_stiffness = 1000.0;      // N/m at the stylus: the device's maximum stiffness
  double wall_damping = 2.0;           // N s/m, along the normal while in contact and moving in
  double wall_offset = 0.0;            // m in B: where the wall is, outside the surface
  bool passivity = true;
  PassivityParams passivity_params;
  double stylus_filter_hz = 5.0;       // Hz: the stylus acceleration estimate (A_h term; see feedback.h)
  double max_extrapolation = 0.05;     // s
};

struct ToolSample {
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m, B
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // m/s
  Eigen::Vector3d a = Eigen::Vector3d::Zero();  // m/s^2
  double stamp_s = 0.0;                         // when it was measured (host clock)
  bool valid = false;
};

struct HapticOutput {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N, D: what the device renders
  Eigen::Vector3d stylus_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d stylus_velocity_B = Eigen::Vector3d::Zero();
  FeedbackForce coupling;                           // Eq. (10), N, D (computed, and saturated per axis)
  Eigen::Vector3d wall = Eigen::Vector3d::Zero();   // N, D
  Eigen::Vector3d proxy_B = Eigen::Vector3d::Zero();
  bool contact = false;
  double penetration = 0.0;  // m at the stylus (D units)
  double damping = 0.0;      // N s/m, the passivity controller's this period
};

class HapticRenderer {
 public:
  // workpiece: nullptr for no virtual wall. The mesh must outlive the renderer.
  HapticRenderer(const HapticRendererParams& params, const WorkspaceMapping& mapping,
                 const geometry::MeshDistance* workpiece);

  // Resets the filters and the proxy, with the stylus at p_D.
  void Reset(const Eigen::Vector3d& p_D);

  // One period: the stylus (m, m/s in D), the latest tool sample, whether Eq. (10) is on (the
  // supervisor's `feedback`), the host time and the period. [rt]
  const HapticOutput& Tick(const Eigen::Vector3d& p_D, const Eigen::Vector3d& v_D, const ToolSample& tool,
                           bool feedback, double now_s, double dt);

  WorkspaceMapping& mapping() { return mapping_; }
  const WorkspaceMapping& mapping() const { return mapping_; }
  const HapticOutput& output() const { return out_; }
  const PassivityController& passivity() const { return passivity_; }
  const HapticRendererParams& params() const { return params_; }

 private:
  HapticRendererParams params_;
  WorkspaceMapping mapping_;
  const geometry::MeshDistance* workpiece_;
  GodObjectProxy proxy_;
  PassivityController passivity_;
  FilteredDerivative stylus_acceleration_;
  HapticOutput out_;
  bool started_ = false;
  bool last_feedback_ = false;
};

}  // namespace avt::haptics
