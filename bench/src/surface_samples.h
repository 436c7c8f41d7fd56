// The model's surface as points with normals, for the registration peers that align to points:
// each triangle sampled at random (seeded) with an expected density of one point per spacing^2,
// in B at the given pose. Header-only, Eigen only: shared by the PCL and Open3D translation units.
#pragma once

#include <random>
#include <vector>

#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"

namespace avt::bench {

inline void SampleSurface(const geometry::Mesh& mesh, const Eigen::Isometry3d& X, double spacing,
                          std::vector<Eigen::Vector3d>* points, std::vector<Eigen::Vector3d>* normals) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = X * mesh.positions[t[0]].cast<double>(), b = X * mesh.positions[t[1]].cast<double>(),
                          c = X * mesh.positions[t[2]].cast<double>();
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double area = 0.5 * cross.norm();
    if (area <= 0.0) continue;
    const Eigen::Vector3d n = cross.normalized();
    const double expected = area / (spacing * spacing);
    int count = static_cast<int>(expected);
    if (u(rng) < expected - count) ++count;  // small triangles count too
    for (int i = 0; i < count; ++i) {
      double r1 = u(rng), r2 = u(rng);
      if (r1 + r2 > 1.0) {
        r1 = 1.0 - r1;
        r2 = 1.0 - r2;
      }
      points->push_back(a + r1 * (b - a) + r2 * (c - a));
      normals->push_back(n);
    }
  }
}

}  // namespace avt::bench
