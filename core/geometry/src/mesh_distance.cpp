#include "avt/geometry/mesh_distance.h"

#include <algorithm>
#include <array>
#include <limits>

namespace avt::geometry {

namespace {

constexpr int kLeafSize = 4;
constexpr int kMaxDepth = 60;  // the traversal stack holds one sibling per level

inline __attribute__((always_inline)) double BoxDistance2(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& p) {
  return (p - p.cwiseMax(box.min()).cwiseMin(box.max())).squaredNorm();
}

}  // namespace

namespace {

// ClosestPointOnTriangle's body, inlined into the search's per-triangle test
inline __attribute__((always_inline)) Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                                                        const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                                                                        Eigen::Vector3d* bary) {
  // the Voronoi regions of the vertices, edges and face, tested in turn
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  auto out = [&](double u, double v, double w) {
    if (bary) *bary = Eigen::Vector3d(u, v, w);
    return Eigen::Vector3d(u * a + v * b + w * c);
  };
  if (d1 <= 0.0 && d2 <= 0.0) return out(1, 0, 0);
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return out(0, 1, 0);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    const double v = d1 / (d1 - d3);
    return out(1 - v, v, 0);
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return out(0, 0, 1);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    const double w = d2 / (d2 - d6);
    return out(1 - w, 0, w);
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return out(0, 1 - w, w);
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return out(1 - v - w, v, w);
}

}  // namespace

Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c, Eigen::Vector3d* bary) {
  return ClosestOnTriangle(p, a, b, c, bary);
}

MeshDistance::MeshDistance(const Mesh& mesh) {
  vertices_.reserve(mesh.positions.size());
  for (const auto& v : mesh.positions) vertices_.push_back(v.cast<double>());
  if (mesh.normals.size() == mesh.positions.size()) {
    for (const auto& n : mesh.normals) normals_.push_back(n.cast<double>().normalized());
  }
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d n = (vertices_[t[1]] - vertices_[t[0]]).cross(vertices_[t[2]] - vertices_[t[0]]);
    if (n.norm() < 1e-18) continue;  // degenerate: cannot be the nearest point's only owner
    triangles_.push_back(t);
    face_normals_.push_back(n.normalized());
  }
  // the triangle indices, grouped by leaf as the hierarchy is built; then the triangles in that order
  std::vector<int32_t> order(triangles_.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int32_t>(i);
  nodes_.reserve(2 * triangles_.size() / kLeafSize + 2);
  if (!triangles_.empty()) Build(&order, 0, static_cast<int32_t>(triangles_.size()), 1);
  packed_.reserve(order.size());
  for (const int32_t t : order) {
    const auto& tri = triangles_[static_cast<size_t>(t)];
    Packed q;
    q.a = vertices_[tri[0]];
    q.b = vertices_[tri[1]];
    q.c = vertices_[tri[2]];
    q.box.extend(q.a);
    q.box.extend(q.b);
    q.box.extend(q.c);
    q.index = t;
    packed_.push_back(q);
  }
}

int32_t MeshDistance::Build(std::vector<int32_t>* order, int32_t first, int32_t count, int depth) {
  depth_ = std::max(depth_, depth);
  const auto index = static_cast<int32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box, centroids;
  for (int32_t i = first; i < first + count; ++i) {
    const auto& t = triangles_[static_cast<size_t>((*order)[static_cast<size_t>(i)])];
    for (uint32_t v : t) box.extend(vertices_[v]);
    centroids.extend((vertices_[t[0]] + vertices_[t[1]] + vertices_[t[2]]) / 3.0);
  }
  nodes_[static_cast<size_t>(index)].box = box;
  if (count <= kLeafSize || depth >= kMaxDepth) {
    nodes_[static_cast<size_t>(index)].first = first;
    nodes_[static_cast<size_t>(index)].count = count;
    return index;
  }
  // split at the median centroid along the longest axis
  int axis;
  centroids.sizes().maxCoeff(&axis);
  const int32_t half = count / 2;
  auto centroid = [&](int32_t t) {
    const auto& tri = triangles_[static_cast<size_t>(t)];
    return vertices_[tri[0]][axis] + vertices_[tri[1]][axis] + vertices_[tri[2]][axis];
  };
  std::nth_element(order->begin() + first, order->begin() + first + half, order->begin() + first + count,
                   [&](int32_t a, int32_t b) { return centroid(a) < centroid(b) || (centroid(a) == centroid(b) && a < b); });
  const int32_t left = Build(order, first, half, depth + 1);
  const int32_t right = Build(order, first + half, count - half, depth + 1);
  nodes_[static_cast<size_t>(index)].left = left;
  nodes_[static_cast<size_t>(index)].right = right;
  return index;
}

void MeshDistance::SetPose(const Eigen::Isometry3d& X_BW) {
  X_BW_ = X_BW;
  X_WB_ = X_BW.inverse();
}

void MeshDistance::TestTriangle(int32_t t, const Eigen::Vector3d& p, ClosestPoint* best, double* best_d2) const {
  const auto& tri = triangles_[static_cast<size_t>(t)];
  TestTriangle(vertices_[tri[0]], vertices_[tri[1]], vertices_[tri[2]], t, p, best, best_d2);
}

inline __attribute__((always_inline)) void MeshDistance::TestTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                                                      const Eigen::Vector3d& c, int32_t t,
                                                                      const Eigen::Vector3d& p, ClosestPoint* best,
                                                                      double* best_d2) const {
  Eigen::Vector3d bary;
  const Eigen::Vector3d q = ClosestOnTriangle(p, a, b, c, &bary);
  const double d2 = (q - p).squaredNorm();
  // ties (a point equidistant from two triangles) go to the lower index: the same as brute force
  if (d2 < *best_d2 || (d2 == *best_d2 && t < best->triangle)) {
    *best_d2 = d2;
    best->point = q;
    best->triangle = t;
    if (normals_.empty()) {
      best->normal = face_normals_[static_cast<size_t>(t)];
    } else {
      const auto& tri = triangles_[static_cast<size_t>(t)];
      best->normal = bary[0] * normals_[tri[0]] + bary[1] * normals_[tri[1]] + bary[2] * normals_[tri[2]];
    }
  }
}

ClosestPoint MeshDistance::Finish(ClosestPoint local, const Eigen::Vector3d& p_local) const {
  if (local.triangle < 0) return local;
  local.distance = (local.point - p_local).norm();
  if (local.normal.norm() > 1e-12) local.normal.normalize();
  local.side = (p_local - local.point).dot(face_normals_[static_cast<size_t>(local.triangle)]) >= 0.0 ? 1 : -1;
  local.point = X_BW_ * local.point;
  local.normal = X_BW_.linear() * local.normal;
  return local;
}

void MeshDistance::Search(const Eigen::Vector3d& p, int32_t hint, ClosestPoint* best, double* best_d2) const {
  if (nodes_.empty()) return;
  if (hint >= 0 && static_cast<size_t>(hint) < triangles_.size()) TestTriangle(hint, p, best, best_d2);
  std::array<int32_t, kMaxDepth + 2> stack;
  int top = 0;
  stack[static_cast<size_t>(top++)] = 0;
  while (top > 0) {
    const Node& node = nodes_[static_cast<size_t>(stack[static_cast<size_t>(--top)])];
    if (BoxDistance2(node.box, p) > *best_d2) continue;
    if (node.left < 0) {
      for (int32_t i = node.first; i < node.first + node.count; ++i) {
        const Packed& t = packed_[static_cast<size_t>(i)];
        // the hint was tested first (again: the same distance, not taken); a triangle whose box
        // lies beyond the bound cannot be nearer (the same test as a node's)
        if (t.index == hint || BoxDistance2(t.box, p) > *best_d2) continue;
        TestTriangle(t.a, t.b, t.c, t.index, p, best, best_d2);
      }
      continue;
    }
    // visit the nearer child first: push it last
    const double dl = BoxDistance2(nodes_[static_cast<size_t>(node.left)].box, p);
    const double dr = BoxDistance2(nodes_[static_cast<size_t>(node.right)].box, p);
    const bool left_first = dl <= dr;
    const int32_t near = left_first ? node.left : node.right, far = left_first ? node.right : node.left;
    const double d_near = left_first ? dl : dr, d_far = left_first ? dr : dl;
    if (d_far <= *best_d2) stack[static_cast<size_t>(top++)] = far;
    if (d_near <= *best_d2) stack[static_cast<size_t>(top++)] = near;
  }
}

ClosestPoint MeshDistance::Query(const Eigen::Vector3d& p_B, int32_t hint) const {
  const Eigen::Vector3d p = X_WB_ * p_B;
  ClosestPoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return best;
  Search(p, hint, &best, &best_d2);
  return Finish(best, p);
}

ClosestPoint MeshDistance::QueryBelow(const Eigen::Vector3d& p_B, double bound, int32_t hint) const {
  const Eigen::Vector3d p = X_WB_ * p_B;
  ClosestPoint best;
  double best_d2 = bound * bound;
  Search(p, hint, &best, &best_d2);
  if (best.triangle < 0) {
    best.distance = bound;
    return best;
  }
  return Finish(best, p);
}

ClosestPoint MeshDistance::OnTriangle(const Eigen::Vector3d& p_B, int32_t t) const {
  ClosestPoint best;
  if (t < 0 || static_cast<size_t>(t) >= triangles_.size()) return best;
  const Eigen::Vector3d p = X_WB_ * p_B;
  double best_d2 = std::numeric_limits<double>::infinity();
  TestTriangle(t, p, &best, &best_d2);
  return Finish(best, p);
}

double MeshDistance::DistanceBelow(const Eigen::Vector3d& p_B, double bound, int32_t* hint) const {
  const Eigen::Vector3d p = X_WB_ * p_B;
  ClosestPoint best;
  double best_d2 = bound * bound;  // only a triangle strictly nearer than the bound is taken
  Search(p, hint ? *hint : -1, &best, &best_d2);
  if (best.triangle < 0) return bound;
  if (hint) *hint = best.triangle;
  return std::sqrt(best_d2);
}

ClosestPoint MeshDistance::BruteForce(const Eigen::Vector3d& p_B) const {
  const Eigen::Vector3d p = X_WB_ * p_B;
  ClosestPoint best;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (size_t t = 0; t < triangles_.size(); ++t) TestTriangle(static_cast<int32_t>(t), p, &best, &best_d2);
  return Finish(best, p);
}

void MeshDistance::Measure(const Eigen::Vector3d& p_B, double* d, Eigen::Vector3d* n, int32_t* hint) const {
  const ClosestPoint c = Query(p_B, hint ? *hint : -1);
  if (hint) *hint = c.triangle;
  *d = c.distance;
  *n = c.distance > 1e-12 ? Eigen::Vector3d((c.point - p_B) / c.distance) : Eigen::Vector3d(-c.normal);
}

}  // namespace avt::geometry
