// Clouds from depth images, in the robot base frame B, and their fusion.
#pragma once

#include <vector>

#include <Eigen/Geometry>

#include "avt/vision/depth_camera.h"

namespace avt::vision {

// Appends the valid pixels of `depth` (every `stride`-th row and column) as points in B, through
// the camera's calibrated pose X_BC.
void BackProject(const float* depth, const CameraIntrinsics& k, const Eigen::Isometry3d& X_BC, int stride,
                 std::vector<Eigen::Vector3d>* points_B);
inline void BackProject(const std::vector<float>& depth, const CameraIntrinsics& k, const Eigen::Isometry3d& X_BC,
                        int stride, std::vector<Eigen::Vector3d>* points_B) {
  BackProject(depth.data(), k, X_BC, stride, points_B);
}

// One point per occupied voxel of `size` (m): the mean of the points in it. Fuses overlapping
// cameras' clouds into one of even density.
std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points, double size);

}  // namespace avt::vision
