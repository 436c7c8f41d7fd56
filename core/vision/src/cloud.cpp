#include "avt/vision/cloud.h"

#include <cmath>
#include <cstdint>

namespace avt::vision {

void BackProject(const float* depth, const CameraIntrinsics& k, const Eigen::Isometry3d& X_BC, int stride,
                 std::vector<Eigen::Vector3d>* points_B) {
  for (int y = 0; y < k.height; y += stride) {
    for (int x = 0; x < k.width; x += stride) {
      const double z = depth[static_cast<size_t>(y) * k.width + x];
      if (!(z > 0.0) || !std::isfinite(z)) continue;
      points_B->push_back(X_BC * Eigen::Vector3d((x - k.cx) * z / k.fx, (y - k.cy) * z / k.fy, z));
    }
  }
}

uint64_t VoxelGrid::Key(const Eigen::Vector3d& p) const {
  const int64_t ix = FloorToInt(p.x() * inv_), iy = FloorToInt(p.y() * inv_), iz = FloorToInt(p.z() * inv_);
  return (static_cast<uint64_t>(ix & 0x1FFFFF) << 42) | (static_cast<uint64_t>(iy & 0x1FFFFF) << 21) |
         static_cast<uint64_t>(iz & 0x1FFFFF);
}

int VoxelGrid::Find(uint64_t key) const {
  if (keys_.empty()) return -1;
  const size_t mask = keys_.size() - 1;
  size_t h = static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 17) & mask;
  while (keys_[h] != kNone) {
    if (keys_[h] == key) return static_cast<int>(cell_of_[h]);
    h = (h + 1) & mask;
  }
  return -1;
}

void VoxelGrid::Build(const std::vector<Eigen::Vector3d>& points, double size) {
  // an open-addressing hash of the voxel keys, ~4x faster than std::unordered_map here
  inv_ = 1.0 / size;
  size_t capacity = 16;
  while (capacity < 2 * points.size()) capacity <<= 1;
  keys_.assign(capacity, kNone);
  cell_of_.resize(capacity);
  means_.clear();
  counts_.clear();
  means_.reserve(points.size() / 2 + 1);
  counts_.reserve(points.size() / 2 + 1);
  for (const auto& p : points) {
    const uint64_t key = Key(p);
    size_t h = static_cast<size_t>((key * 0x9E3779B97F4A7C15ull) >> 17) & (capacity - 1);
    while (keys_[h] != kNone && keys_[h] != key) h = (h + 1) & (capacity - 1);
    if (keys_[h] == kNone) {
      keys_[h] = key;
      cell_of_[h] = static_cast<uint32_t>(means_.size());
      means_.push_back(p);
      counts_.push_back(1);
    } else {
      means_[cell_of_[h]] += p;
      ++counts_[cell_of_[h]];
    }
  }
  for (size_t i = 0; i < means_.size(); ++i) means_[i] /= static_cast<double>(counts_[i]);
}

std::vector<Eigen::Vector3d> VoxelDownsample(const std::vector<Eigen::Vector3d>& points, double size) {
  VoxelGrid grid;
  grid.Build(points, size);
  return grid.means();
}

}  // namespace avt::vision
