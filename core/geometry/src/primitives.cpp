#include <cmath>
#include <numbers>

#include "avt/geometry/mesh.h"

namespace avt::geometry {

namespace {

void AddQuad(Mesh* m, const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
             const Eigen::Vector3f& d, const Eigen::Vector3f& normal) {
  const auto i = static_cast<uint32_t>(m->positions.size());
  for (const auto* p : {&a, &b, &c, &d}) {
    m->positions.push_back(*p);
    m->normals.push_back(normal);
  }
  m->triangles.push_back({i, i + 1, i + 2});
  m->triangles.push_back({i, i + 2, i + 3});
}

}  // namespace

Mesh MakeBox(const Eigen::Vector3d& size, const Eigen::Isometry3d& X) {
  Mesh m;
  const Eigen::Vector3f h = (0.5 * size).cast<float>();
  // each face: counter-clockwise seen from outside
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign : {-1, 1}) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = static_cast<float>(sign);
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      Eigen::Vector3f du = Eigen::Vector3f::Zero(), dv = Eigen::Vector3f::Zero();
      du[u] = h[u];
      dv[v] = h[v];
      if (sign < 0) std::swap(du, dv);
      const Eigen::Vector3f c = n.cwiseProduct(h);
      AddQuad(&m, c - du - dv, c + du - dv, c + du + dv, c - du + dv, n);
    }
  }
  const Eigen::Isometry3f Xf = X.cast<float>();
  for (auto& p : m.positions) p = Xf * p;
  for (auto& n : m.normals) n = Xf.linear() * n;
  return m;
}

Mesh MakeCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius, int segments) {
  Mesh m;
  const Eigen::Vector3d axis = (b - a).normalized();
  const Eigen::Vector3d ref = std::abs(axis.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = axis.cross(ref).normalized();
  const Eigen::Vector3d e2 = axis.cross(e1);
  auto ring = [&](int k) {
    const double t = 2.0 * std::numbers::pi * k / segments;
    return Eigen::Vector3d(std::cos(t) * e1 + std::sin(t) * e2);
  };
  // side: smooth normals
  for (int k = 0; k < segments; ++k) {
    const Eigen::Vector3d r = ring(k);
    m.positions.push_back((a + radius * r).cast<float>());
    m.normals.push_back(r.cast<float>());
    m.positions.push_back((b + radius * r).cast<float>());
    m.normals.push_back(r.cast<float>());
  }
  for (int k = 0; k < segments; ++k) {
    const auto i0 = static_cast<uint32_t>(2 * k), i1 = static_cast<uint32_t>(2 * ((k + 1) % segments));
    m.triangles.push_back({i0, i1, i0 + 1});
    m.triangles.push_back({i1, i1 + 1, i0 + 1});
  }
  // caps: flat normals, a fan around a centre vertex
  for (int cap = 0; cap < 2; ++cap) {
    const Eigen::Vector3d c = cap == 0 ? a : b;
    const Eigen::Vector3f n = (cap == 0 ? -axis : axis).cast<float>();
    const auto centre = static_cast<uint32_t>(m.positions.size());
    m.positions.push_back(c.cast<float>());
    m.normals.push_back(n);
    for (int k = 0; k < segments; ++k) {
      m.positions.push_back((c + radius * ring(k)).cast<float>());
      m.normals.push_back(n);
    }
    for (int k = 0; k < segments; ++k) {
      const uint32_t p = centre + 1 + static_cast<uint32_t>(k);
      const uint32_t q = centre + 1 + static_cast<uint32_t>((k + 1) % segments);
      if (cap == 0) {
        m.triangles.push_back({centre, q, p});
      } else {
        m.triangles.push_back({centre, p, q});
      }
    }
  }
  return m;
}

}  // namespace avt::geometry
