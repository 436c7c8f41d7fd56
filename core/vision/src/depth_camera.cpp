#include "avt/vision/depth_camera.h"

#include <cmath>

namespace avt::vision {

CameraIntrinsics KinectV1() { return {}; }

CameraIntrinsics KinectV2() {
  CameraIntrinsics k;
  k.width = 512;
  k.height = 424;
  k.fx = k.fy = 365.5;
  k.cx = 255.5;
  k.cy = 211.5;
  k.min_depth = 0.5;
  k.max_depth = 4.5;
  return k;
}

namespace {

// Fast draws for 300 k pixels at 30 Hz: standard normals from a table of 2^16 (made once from a
// seeded generator), picked by a xorshift generator seeded from the caller's rng for each image.
struct FastRandom {
  static const std::vector<double>& Normals() {
    static const std::vector<double> table = [] {
      std::mt19937 g(20121213);
      std::normal_distribution<double> d(0.0, 1.0);
      std::vector<double> t(1 << 16);
      for (auto& x : t) x = d(g);
      return t;
    }();
    return table;
  }
  explicit FastRandom(std::mt19937& rng) : state((static_cast<uint64_t>(rng()) << 32) | rng() | 1u) {}
  uint64_t Next() {
    state ^= state << 13;
    state ^= state >> 7;
    state ^= state << 17;
    return state;
  }
  double Gauss() { return Normals()[Next() & 0xFFFF]; }
  double Uniform() { return static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0); }
  uint64_t state;
};

}  // namespace

void ApplyDepthNoise(const CameraIntrinsics& k, const DepthNoise& n, std::mt19937& rng, std::vector<float>* depth) {
  const int w = k.width, h = k.height;
  const std::vector<float> ideal = *depth;
  FastRandom fast(rng);
  auto gauss = [&](std::mt19937&) { return fast.Gauss(); };
  auto u = [&](std::mt19937&) { return fast.Uniform(); };
  const double cos_max = std::cos(n.max_incidence_deg * M_PI / 180.0);
  auto at = [&](int x, int y) { return ideal[static_cast<size_t>(y) * w + x]; };
  auto point = [&](int x, int y) {
    const double z = at(x, y);
    return Eigen::Vector3d((x - k.cx) * z / k.fx, (y - k.cy) * z / k.fy, z);
  };
  for (int y = 0; y < h; ++y) {
    for (int x = 0; x < w; ++x) {
      float& out = (*depth)[static_cast<size_t>(y) * w + x];
      // the lateral noise: the depth of a neighbouring ray (nearest pixel of a jittered position)
      const int sx = std::clamp(static_cast<int>(std::lround(x + n.lateral_px * gauss(rng))), 0, w - 1);
      const int sy = std::clamp(static_cast<int>(std::lround(y + n.lateral_px * gauss(rng))), 0, h - 1);
      const double z = at(sx, sy);
      if (!(z >= k.min_depth && z <= k.max_depth) || u(rng) < n.dropout) {
        out = 0.0f;
        continue;
      }
      // incidence from the local surface normal (central differences of the ideal image)
      if (x > 0 && y > 0 && x + 1 < w && y + 1 < h && at(x - 1, y) > 0 && at(x + 1, y) > 0 && at(x, y - 1) > 0 &&
          at(x, y + 1) > 0) {
        const Eigen::Vector3d nrm = (point(x + 1, y) - point(x - 1, y)).cross(point(x, y + 1) - point(x, y - 1));
        const Eigen::Vector3d ray = point(x, y).normalized();
        if (nrm.norm() > 0 && std::abs(nrm.normalized().dot(ray)) < cos_max) {
          out = 0.0f;
          continue;
        }
      }
      const double sigma = n.axial_a + n.axial_b * (z - n.axial_z0) * (z - n.axial_z0);
      out = static_cast<float>(z + sigma * gauss(rng));
    }
  }
}

Eigen::Isometry3d LookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up) {
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(up);
  if (x.norm() < 1e-6) x = z.cross(Eigen::Vector3d::UnitX());
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);  // image rows go down
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear().col(0) = x;
  X.linear().col(1) = y;
  X.linear().col(2) = z;
  X.translation() = eye;
  return X;
}

}  // namespace avt::vision
