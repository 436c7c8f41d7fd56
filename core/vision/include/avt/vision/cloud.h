// Clouds from depth images, in the robot base frame B, and their fusion.
#pragma once

#include <cstdint>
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

// floor(v) as an integer, for |v| < 2^62: the same value as static_cast<int64_t>(std::floor(v)) without
// the library call that std::floor is on the x86-64 baseline (no SSE4.1 rounding instruction)
inline int64_t FloorToInt(double v) {
  const auto i = static_cast<int64_t>(v);  // toward zero
  return i - static_cast<int64_t>(static_cast<double>(i) > v);
}

// The occupied voxels of `size` (m) of a cloud, each the mean of its points, in first-seen order
// (deterministic), and found again by position: which cell a point of another cloud falls in.
class VoxelGrid {
 public:
  void Build(const std::vector<Eigen::Vector3d>& points, double size);
  const std::vector<Eigen::Vector3d>& means() const { return means_; }
  // The cell p falls in, or -1 (none of the built points did).
  int Find(const Eigen::Vector3d& p) const { return Find(Key(p)); }
  // The voxel's key of p (21 bits an axis), for callers that skip a search when it repeats.
  uint64_t Key(const Eigen::Vector3d& p) const;
  int Find(uint64_t key) const;

 private:
  static constexpr uint64_t kNone = ~uint64_t{0};  // 63-bit keys: all ones never occurs
  double inv_ = 1.0;
  std::vector<uint64_t> keys_;  // open addressing, a power of two
  std::vector<uint32_t> cell_of_;
  std::vector<Eigen::Vector3d> means_;
  std::vector<uint32_t> counts_;
};

// One point per occupied voxel of `size` (m): the mean of the points in it. Fuses overlapping
// cameras' clouds into one of even density.
std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points, double size);

}  // namespace avt::vision
