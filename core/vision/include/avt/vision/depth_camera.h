// Depth cameras as the paper uses them (Section 5.1): three Kinect v1 to place the workpiece and a
// Kinect v2 for the non-modelled scene. Pinhole models, and the measured noise of the Kinect v1
// applied to ideal depth images (from render::DepthRenderer):
//   axial sigma(z) = 1.2 mm + 1.9 mm * (z - 0.4 m)^2 / m^2   (Nguyen, Izadi & Lovell 2012, at 0-60 deg)
//   lateral sigma  = 0.8 px                                   (the same paper's lateral noise, in pixels)
//   invalid pixels beyond the range, where the surface is seen at more than max_incidence from the
//   ray (the structured-light pattern is lost), and a random `dropout` fraction.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "avt/geometry/pinhole.h"

namespace avt::vision {

using CameraIntrinsics = geometry::PinholeCamera;
CameraIntrinsics KinectV1();  // 640 x 480, fx 594.2, fy 591.0 (Smisek et al. 2011 calibration)
CameraIntrinsics KinectV2();  // 512 x 424, fx 365.5, fy 365.5, range 0.5-4.5 m

// One camera's frame: row-major depths (m, 0/NaN invalid) with the camera's calibration.
struct DepthView {
  const float* depth = nullptr;
  CameraIntrinsics k;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
};

struct DepthNoise {
  double axial_a = 0.0012, axial_b = 0.0019, axial_z0 = 0.4;  // m, m/m^2, m
  double lateral_px = 0.8;
  double max_incidence_deg = 75.0;
  double dropout = 0.01;
};

// Noise, invalid pixels (set to 0) on an ideal depth image (m along the optical axis, row-major).
void ApplyDepthNoise(const CameraIntrinsics& k, const DepthNoise& noise, std::mt19937& rng, std::vector<float>* depth);

// A camera's optical frame (z forward, x right, y down) at `eye` looking at `target`.
Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                         const Eigen::Vector3d& up = Eigen::Vector3d::UnitZ());

}  // namespace avt::vision
