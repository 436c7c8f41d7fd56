// Workpiece registration: from its nominal pose, the actual pose of the workpiece model in the
// depth cameras' frames (paper Section 2: "the ICP method"), robust to what is not the workpiece
// (an arm over it, clutter on the table).
//
// Method (docs/VISION.md has the measurements behind each choice):
//  - The points: every valid pixel of every view, back-projected through the camera's calibrated
//    pose, cropped to the nominal model's bounds (plus the largest misplacement expected), evened
//    on a voxel grid (overlapping cameras fused to one density).
//  - The silhouette: pairs of neighbouring pixels of one view where the first sees the workpiece
//    and the second a background at least `silhouette_jump` deeper (the table beyond the door's
//    edge). The workpiece's edge crosses between the two rays; their midpoint, where both rays
//    meet the model's surface plane, is an unbiased sample of the edge (the pixel grid's phase is
//    uniform and a depth camera's edge blur is symmetric) with no axial noise in it (the rays are
//    exact, only the depth is noisy). A sheet like a car door gives its in-plane position only
//    through its edges: the surface points constrain the three other directions.
//  - ICP: point-to-plane against the mesh itself (exact closest points and normals through
//    geometry::MeshDistance, not a sampled copy of the model) plus the silhouette residual (the
//    midpoint's signed in-plane distance to the model's boundary), Gauss-Newton on SE(3) with
//    Cauchy weights whose scale anneals from initial_scale (the coarse stage: it tolerates
//    centimetres of misplacement) to final_scale (the sensor's noise), narrowing only after a step
//    that moved the points less than the scale (so a part 10 cm / 15 deg off is pulled in while the
//    kernel is still wide), and a gate at two scales
//    (the arm, the clutter, the table). Correspondences run on `threads` threads.
//
// The result carries the RMS point-to-plane residual of the inliers, the inlier fraction, the
// conditioning of the six directions (the smallest over the largest eigenvalue of the Gauss-Newton
// matrix, rotation scaled by the model's size: near 0 means a direction the data does not
// constrain, e.g. sliding along a flat plate whose edges are out of view) and a confidence from
// both.
#pragma once

#include <cstdint>
#include <unordered_map>
#include <vector>

#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/vision/depth_camera.h"

namespace avt::vision {

struct RegistrationParams {
  double max_offset = 0.05;      // m: the largest misplacement expected (widens the crop)
  int pixel_stride = 2;          // the surface points from every pixel_stride-th row and column (the
                                 // silhouette looks at every pixel)
  double voxel = 0.005;          // m: the surface points evened on this grid
  size_t max_points = 15000;     // after it (a deterministic stride beyond)
  double initial_scale = 0.03;   // m
  double final_scale = 0.004;    // m: twice the Kinect's axial noise at 1 m (measured better than 2 mm:
                                 // the Cauchy weights then average the noise instead of trimming it)
  double silhouette_jump = 0.012; // m: a neighbour pixel this far behind the surface's plane is the
                                 // background beyond an edge
  int max_iterations = 80;
  int threads = 2;
};

struct RegistrationResult {
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();  // the registered pose of the model in B
  double rms_residual = 0.0;     // m, point-to-plane, inliers
  double inlier_fraction = 0.0;  // of the points used
  size_t points_used = 0, inliers = 0;
  size_t silhouette_pairs = 0;   // found in the views (near the model's bounds)
  size_t silhouette_inliers = 0; // of them, on the model's edge at the result
  int iterations = 0;
  bool converged = false;
  double conditioning = 0.0;     // smallest / largest eigenvalue of the normal equations
  double confidence = 0.0;       // [0, 1]
  double prepare_s = 0.0, total_s = 0.0;  // wall time: the points and pairs, the whole registration
};

// How well the model's edges at a pose match the views' silhouette.
struct EdgeFit {
  size_t candidates = 0;            // silhouette candidates near the model's bounds
  size_t pairs = 0;                 // of them, on the model's edge (within 6 cm)
  double shift_m = 0.0;             // the in-plane shift of the real edges from the model's (least squares)
  Eigen::Vector3d shift_B = Eigen::Vector3d::Zero();  // the same, as a vector in B
};

// Registers one workpiece model, again and again (the model's hierarchy and boundary are built
// once; buffers are kept between calls). Not thread-safe: one registration at a time.
class WorkpieceRegistration {
 public:
  explicit WorkpieceRegistration(const geometry::Mesh& model, const RegistrationParams& params = {});

  // The pose of the model in B seen by `views`, starting from X_BW_start (the nominal pose, or
  // the pose in use).
  RegistrationResult Register(const std::vector<DepthView>& views, const Eigen::Isometry3d& X_BW_start);

  // The silhouette of `views` against the model at X_BW: a slide of the part in its own plane, which
  // surface distances do not see (a sheet slid along itself stays on its own surface).
  EdgeFit CheckEdges(const std::vector<DepthView>& views, const Eigen::Isometry3d& X_BW);

  // The last registration's points (cropped, on the voxel grid), in B: what benchmarks hand peers.
  std::vector<Eigen::Vector3d> PointsInB() const;
  const RegistrationParams& params() const { return params_; }
  size_t boundary_segments() const { return segments_.size(); }

 private:
  struct SilhouettePair {
    Eigen::Vector3d point;  // the workpiece pixel's point (start frame: X_BW_start^-1 applied)
    Eigen::Vector3d eye;    // the camera's centre
    Eigen::Vector3d ray;    // the background pixel's ray (unit)
    double range;           // m: how far along it the background pixel's depth is
  };
  struct Segment {          // a boundary edge of the model: a, b and the outward in-plane direction
    Eigen::Vector3d a, b, outward;
  };
  struct Band {  // one band of rows of one view: its points and silhouette candidates
    std::vector<Eigen::Vector3d> points;
    std::vector<SilhouettePair> pairs;
  };
  // points (with_points) and silhouette candidates of `views` in the model's frame at X_BW, on
  // params_.threads threads
  void Prepare(const std::vector<DepthView>& views, const Eigen::Isometry3d& X_BW, bool with_points);
  // rows [y0, y1) of view v (X_WB: the model frame from B; box: the crop in the model frame)
  void ScanRows(const DepthView& v, const Eigen::Isometry3d& X_WB, const Eigen::AlignedBox3d& box, int y0, int y1,
                bool with_points, Band* band) const;
  // The silhouette residual of pair s with the points moved by T: the pair's edge midpoint m, the
  // outward direction o of the model's nearest boundary edge, r = the midpoint's signed distance
  // beyond it; false when its workpiece pixel lies farther than surface_gate from the model's
  // surface, or the midpoint farther than `gate` from the model's edge.
  // `reuse`: the workpiece pixel's nearest point on *hint alone (MeshDistance::OnTriangle).
  bool Silhouette(const SilhouettePair& s, const Eigen::Isometry3d& T, double surface_gate, double gate, bool reuse,
                  int32_t* hint, Eigen::Vector3d* m, Eigen::Vector3d* outward, double* r) const;
  // the nearest boundary segment to p within one grid cell, or -1
  int32_t NearestSegment(const Eigen::Vector3d& p, Eigen::Vector3d* closest) const;

  RegistrationParams params_;
  geometry::MeshDistance surface_;  // the model in its own frame
  Eigen::AlignedBox3d bounds_;
  double length_ = 0.1;             // rotation scale (m)
  std::vector<Segment> segments_;
  double cell_ = 0.06;              // m: the boundary grid's cell (the widest gate)
  std::unordered_map<uint64_t, std::vector<int32_t>> grid_;

  Eigen::Isometry3d X_BW_start_ = Eigen::Isometry3d::Identity();
  std::vector<Eigen::Vector3d> cropped_, points_;
  std::vector<SilhouettePair> pairs_;
  std::vector<Band> bands_;
  std::vector<int32_t> hints_, pair_hints_;
  std::vector<float> last_distance_, moved_at_, pair_moved_at_;
};

}  // namespace avt::vision
