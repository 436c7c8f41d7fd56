// The vision system of a running cell (paper Sections 2 and 3.2), on the frames of its depth
// cameras: the workpiece registered from the registration cameras' fused cloud (before the task,
// and again when the fit degrades: the workpiece was bumped), the fit of the registered model
// watched on every new set of frames, and the non-modelled data — each point's distance to the
// model and the intrusion verdict — on every frame of every camera.
//
// Not on a real-time path: the host calls it when frames arrive (the cell runs it between control
// periods in simulated time; see docs/VISION.md for what that means on the wall clock).
#pragma once

#include <array>

#include <vector>

#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/vision/depth_camera.h"
#include "avt/vision/non_modelled.h"
#include "avt/vision/cloud.h"
#include "avt/vision/registration.h"

namespace avt::vision {

struct CellVisionParams {
  RegistrationParams registration;
  // a registration below it is refused (the previous pose is kept). The door seen by three Kinect v1
  // registers at about 0.85 (conditioning 0.02-0.03, its silhouette in view); with no edge in view
  // a sheet's in-plane directions are weakly constrained (conditioning ~0.003: about 0.25); views
  // that miss the workpiece give few inliers and a confidence near 0
  double min_confidence = 0.1;
  IntrusionParams intrusion;
  int cloud_stride = 2;          // px: every stride-th row and column of a frame for the checks
  double cloud_voxel = 0.01;     // m: the checks' cloud is evened on this grid
  // the fit: points within fit_band of the registered model's surface (inside its bounds + the
  // band) are the workpiece; the median of their distances beyond refit_distance, or fewer than
  // min_fit_fraction of the points in the bounds near the surface, is a degraded fit
  double fit_band = 0.02;        // m
  double refit_distance = 0.003; // m: the Kinect's noise at 1 m gives a median of about 1.3 mm
  double min_fit_fraction = 0.5;
  int fit_stride = 4;            // px
  // the silhouette: a slide of the workpiece in its own plane beyond refit_distance is a degraded
  // fit too, when at least min_edge_pairs silhouette pairs see the model's edges (fewer: the edges
  // are out of view or hidden, and the silhouette says nothing)
  size_t min_edge_pairs = 100;
};

struct FitCheck {
  double median_m = 0.0;   // median distance of the workpiece's points to the registered model
  double fraction = 0.0;   // of the points in the model's bounds, those within the band
  size_t points = 0;       // in the bounds
  double edge_shift_m = 0.0;  // the in-plane shift of the real edges from the model's (silhouette)
  size_t edge_pairs = 0;      // silhouette pairs on the model's edge
  bool degraded = false;
};

class CellVision {
 public:
  CellVision(const CellVisionParams& params, geometry::Mesh workpiece, const Eigen::Isometry3d& X_BW_nominal);

  // Modelled objects besides the workpiece (the table, the robot's links): for the distances and
  // the intrusion check. Returns a handle for SetModelledPose.
  int AddModelled(const geometry::Mesh& mesh, const Eigen::Isometry3d& X_B = Eigen::Isometry3d::Identity());
  void SetModelledPose(int object, const Eigen::Isometry3d& X_B);

  // `views` register the workpiece (WorkpieceRegistration: surface points and silhouette), starting
  // from the pose in use; accepted (the pose in use changes) when the result's confidence reaches min_confidence.
  RegistrationResult Register(const std::vector<DepthView>& views, bool* accepted = nullptr);
  // How well the model at the pose in use explains what `views` see of it.
  FitCheck CheckFit(const std::vector<DepthView>& views);
  // The checks' cloud of `views` (stride, voxel), each point's distance to the model, the verdict.
  const Intrusion& CheckIntrusion(const std::vector<DepthView>& views);

  const Eigen::Isometry3d& X_BW() const { return X_BW_; }
  void SetWorkpiecePose(const Eigen::Isometry3d& X_BW);
  const geometry::Mesh& workpiece() const { return workpiece_; }
  const CellVisionParams& params() const { return params_; }
  // The last CheckIntrusion's cloud (B) and per-point distances (m): what the renderer colours.
  const std::vector<Eigen::Vector3d>& cloud() const { return cloud_; }
  const std::vector<float>& distances() const { return distances_; }
  const Intrusion& intrusion() const { return intrusion_; }
  // What the operator sees at full resolution: every `stride`-th pixel of `views` (those the last
  // CheckIntrusion took) appended as x, y, z in B and the distance to the model of the check's
  // voxel the point falls in — where the check had no point in that voxel (a sliver its
  // stride skipped), the previous point's of the scan: its neighbour in the image.
  void FullCloud(const std::vector<DepthView>& views, int stride, std::vector<std::array<float, 4>>* out) const;

 private:
  CellVisionParams params_;
  geometry::Mesh workpiece_;
  Eigen::Isometry3d X_BW_;
  geometry::MeshDistance workpiece_distance_;
  WorkpieceRegistration registration_;
  ModelDistance model_;
  int workpiece_object_ = -1;
  std::vector<Eigen::Vector3d> scratch_, cloud_;
  VoxelGrid grid_;  // the last check's voxels (cloud_ are their means)
  std::vector<float> distances_;
  Intrusion intrusion_;
};

}  // namespace avt::vision
