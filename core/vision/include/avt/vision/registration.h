// Workpiece registration: from its nominal pose, the actual pose of the workpiece model in the
// fused cloud (paper Section 2: "the ICP method"), robust to what is not the workpiece (an arm
// over it, clutter on the table).
//
// Method: crop the cloud to the nominal model's bounds (plus the largest misplacement expected),
// subsample it on a voxel grid, then point-to-plane ICP against the mesh itself (exact closest
// points and normals through geometry::MeshDistance, not a sampled copy of the model), Gauss-Newton
// on SE(3) with Cauchy weights whose scale anneals from initial_scale (the coarse stage: it
// tolerates centimetres of misplacement) to final_scale (the fine stage: the sensor's noise), and a
// gate that drops points farther than 3 scales from the surface (the arm, the clutter, the table
// beyond the door's edges). Correspondences run on `threads` threads.
//
// The result carries the RMS point-to-plane residual of the inliers, the inlier fraction, the
// conditioning of the six directions (the smallest over the largest eigenvalue of the Gauss-Newton
// matrix, rotation scaled by the model's size: near 0 means a direction the cloud does not
// constrain, e.g. sliding along a flat plate) and a confidence from both.
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"

namespace avt::vision {

struct RegistrationParams {
  double max_offset = 0.05;      // m: the largest misplacement expected (widens the crop)
  double voxel = 0.003;          // m: subsampling of the cropped cloud
  size_t max_points = 40000;     // after subsampling (a deterministic stride beyond it)
  double initial_scale = 0.03;   // m
  double final_scale = 0.004;    // m: twice the Kinect's axial noise at 1 m (measured better than 2 mm:
                                 // the Cauchy weights then average the noise instead of trimming it)
  int max_iterations = 80;
  int threads = 2;
};

struct RegistrationResult {
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();  // the registered pose of the model in B
  double rms_residual = 0.0;     // m, point-to-plane, inliers
  double inlier_fraction = 0.0;  // of the points used
  size_t points_used = 0, inliers = 0;
  int iterations = 0;
  bool converged = false;
  double conditioning = 0.0;     // smallest / largest eigenvalue of the normal equations
  double confidence = 0.0;       // [0, 1]
};

// The points registration works on: `cloud_B` cropped to the model's bounds at its nominal pose
// (widened by max_offset), evened on the voxel grid, thinned to max_points; in the nominal model
// frame (X_BW_nominal^-1 applied). Exposed so that benchmarks can hand peers the same points.
std::vector<Eigen::Vector3d> PrepareRegistrationCloud(const std::vector<Eigen::Vector3d>& cloud_B,
                                                      const geometry::Mesh& model, const Eigen::Isometry3d& X_BW_nominal,
                                                      const RegistrationParams& params = {});

RegistrationResult RegisterWorkpiece(const std::vector<Eigen::Vector3d>& cloud_B, const geometry::Mesh& model,
                                     const Eigen::Isometry3d& X_BW_nominal, const RegistrationParams& params = {});

}  // namespace avt::vision
