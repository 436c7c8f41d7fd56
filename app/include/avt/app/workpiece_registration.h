// Registration in a simulated cell: three simulated Kinect v1 (depth through EGL, the Kinect's
// noise) look at the workpiece where it really is, the fused cloud is registered against the
// model from its nominal pose (core/vision), and the registered pose is what {d, n} uses — as the
// paper's vision system does before the task. The simulation knows the truth, so the error is
// reported too.
#pragma once

#include <Eigen/Geometry>

#include "avt/config/cell_config.h"
#include "avt/vision/registration.h"

namespace avt::app {

struct SimulatedRegistration {
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();  // registered
  vision::RegistrationResult result;
  double error_m = 0.0;    // the largest displacement of a model vertex from the truth
  double error_rad = 0.0;  // the rotation's error
  size_t cloud_points = 0;
  double seconds = 0.0;    // wall time of rendering, fusion and registration
};

// Throws std::runtime_error when there is no EGL (offscreen rendering) to simulate the cameras.
SimulatedRegistration RegisterWithSimulatedCameras(const config::CellConfig& cell, const Eigen::Isometry3d& X_BW_actual,
                                                   const Eigen::Isometry3d& X_BW_nominal, uint32_t seed = 1);

}  // namespace avt::app
