// The peers our registration is measured against in `avteleop-bench registration`: PCL's own ICP
// (point-to-point) and point-to-plane ICP, on the same cloud. The only translation unit of the
// project that includes PCL's headers (they cost ~15 s each to compile).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"

namespace avt::bench {

struct PeerResult {
  std::string name;
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();  // the workpiece pose found
  double ms = 0.0;
  bool converged = false;
  size_t source_points = 0, target_points = 0;
};

// Whether this build has PCL (false: the peers are not built; PclPeers returns nothing).
bool HavePcl();

// PCL ICP and point-to-plane ICP aligning `cloud_B` (the scene, cropped and voxelised as ours is)
// to the model's surface sampled every `spacing` m at its nominal pose.
std::vector<PeerResult> PclPeers(const std::vector<Eigen::Vector3d>& cloud_B, const geometry::Mesh& model,
                                 const Eigen::Isometry3d& X_BW_nominal, double spacing);

}  // namespace avt::bench
