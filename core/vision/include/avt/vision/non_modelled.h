// Non-modelled data (paper Section 3.2): the cloud's points that the cell's model does not
// explain — a person's arm, a cable, a misplaced part. Each point's distance to the modelled
// surfaces (the robot at its current joint state, the workpiece at its registered pose, the table)
// is what the renderer colours; a cluster of unexplained points inside the robot's workspace
// raises a warning (and stops the robot where the cell config says so: the supervisor's part).
// The paper leaves this to the operator's eyes; we also do it for them.
#pragma once

#include <memory>
#include <vector>

#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"

namespace avt::vision {

struct IntrusionParams {
  double explained = 0.025;        // m: a point this close to a modelled surface is explained
  double voxel = 0.02;             // m: the grid the clusters are grown on (26-neighbourhood)
  int min_cluster_points = 40;     // fewer unexplained points together are noise
  Eigen::AlignedBox3d workspace{Eigen::Vector3d(-0.2, -0.9, 0.0), Eigen::Vector3d(1.1, 0.9, 1.3)};  // m, B
};

struct Intrusion {
  bool detected = false;
  size_t unexplained = 0;          // points not explained by the model (anywhere)
  size_t largest_cluster = 0;      // points in the largest unexplained cluster inside the workspace
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  // of that cluster, B
};

class ModelDistance {
 public:
  // A modelled object: its mesh (copied into a query structure) and a handle to move it.
  int Add(const geometry::Mesh& mesh, const Eigen::Isometry3d& X_B = Eigen::Isometry3d::Identity());
  void SetPose(int object, const Eigen::Isometry3d& X_B);
  // The distance of p (B) to the nearest modelled surface (m), exact. `hints`: a triangle per
  // object (num_objects() of them, -1 for none), each set to that object's nearest triangle when
  // it was searched: for points in scan order (a camera's pixels, their voxels in insertion
  // order) the previous point's triangle makes the first bound tight. Each object's search is
  // bounded by the nearest surface found so far on the others.
  double Distance(const Eigen::Vector3d& p, int32_t* hints) const;
  int num_objects() const { return static_cast<int>(objects_.size()); }

 private:
  std::vector<std::unique_ptr<geometry::MeshDistance>> objects_;
  std::vector<Eigen::AlignedBox3d> boxes_;  // bounds in B, for skipping far objects
  std::vector<geometry::Mesh> meshes_;
};

// Distances of every point (for the renderer's colormap) and the intrusion verdict.
Intrusion DetectIntrusion(const std::vector<Eigen::Vector3d>& cloud_B, const ModelDistance& model,
                          const IntrusionParams& params, std::vector<float>* distances = nullptr);

}  // namespace avt::vision
