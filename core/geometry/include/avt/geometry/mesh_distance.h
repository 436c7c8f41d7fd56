// The nearest point of a triangle mesh: the {d, n} of the paper's vision system (Section 4, Fig. 5).
//
// d is the distance from a query point (the tool) to the nearest point of the workpiece surface,
// n the unit vector from the query point towards that point. The mesh is in its own frame W; a
// pose X_BW (the registered pose of the workpiece) places it in the robot base frame B.
// Queries run on the control loop: a bounding-volume hierarchy over the triangles, traversed
// nearest-first with a fixed-size stack; a triangle hint (the previous period's answer) makes the
// first bound tight. Query() allocates nothing and is exact (the same point as a brute-force
// search, to round-off).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "avt/geometry/mesh.h"

namespace avt::geometry {

struct ClosestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // nearest point of the surface
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ(); // outward surface normal there (vertex normals interpolated, else face)
  double distance = 0.0;                             // m, >= 0
  int32_t triangle = -1;                             // index of the triangle it lies on
  // +1 when the query point is on the outward side of the surface, -1 behind it
  int side = 1;
};

class MeshDistance {
 public:
  // Builds the hierarchy (allocates; main thread). The mesh is copied in double precision.
  explicit MeshDistance(const Mesh& mesh);

  // Pose of the mesh frame in B; queries and results are in B. [main-thread, or between queries]
  void SetPose(const Eigen::Isometry3d& X_BW);
  const Eigen::Isometry3d& pose() const { return X_BW_; }

  // The nearest surface point to p_B. `hint`: a triangle likely to be near (e.g. the previous
  // result), or -1. Allocates nothing. [rt]
  ClosestPoint Query(const Eigen::Vector3d& p_B, int32_t hint = -1) const;

  // Query's answer where the surface lies strictly nearer than `bound`, else triangle = -1 and
  // distance = bound (the point is at least that far): the search prunes everything beyond the
  // bound, so a far point costs little. Allocates nothing. [rt]
  ClosestPoint QueryBelow(const Eigen::Vector3d& p_B, double bound, int32_t hint = -1) const;

  // The nearest point of triangle t alone (t: a `triangle` this mesh returned): for callers that
  // know the nearest triangle cannot have changed, or accept that it may have (an iteration that
  // reuses last iteration's correspondences). Allocates nothing. [rt]
  ClosestPoint OnTriangle(const Eigen::Vector3d& p_B, int32_t t) const;

  // The paper's {d, n}: distance and unit vector from p_B towards the nearest point. When p_B is
  // on the surface (d == 0), n is minus the surface normal. [rt]
  void Measure(const Eigen::Vector3d& p_B, double* d, Eigen::Vector3d* n, int32_t* hint = nullptr) const;

  // min(bound, the distance from p_B to the surface), without the point and normal: the nearest
  // triangle is sought only strictly inside the bound, so a caller that already knows a nearer
  // surface (another object) prunes this one's search. `hint` as Query's, set to the nearest
  // triangle when one lies within the bound. Allocates nothing. [rt]
  double DistanceBelow(const Eigen::Vector3d& p_B, double bound, int32_t* hint = nullptr) const;

  // The same answer by checking every triangle (for tests and benchmarks).
  ClosestPoint BruteForce(const Eigen::Vector3d& p_B) const;

  size_t num_triangles() const { return triangles_.size(); }
  int depth() const { return depth_; }

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    int32_t left = -1, right = -1;  // children, or -1 for a leaf
    int32_t first = 0, count = 0;   // leaf: range in packed_
  };
  // A leaf's triangle, stored in leaf order: its vertices (the same doubles as vertices_, so
  // every distance is bit-for-bit the brute force's), its box (a triangle farther than the bound
  // is skipped before the exact test) and its index
  struct Packed {
    Eigen::AlignedBox3d box;
    Eigen::Vector3d a, b, c;
    int32_t index = 0;
  };
  // the hierarchy over order[first, first + count), which it groups by leaf
  int32_t Build(std::vector<int32_t>* order, int32_t first, int32_t count, int depth);
  // triangle t (its vertices a, b, c) against the best so far
  void TestTriangle(int32_t t, const Eigen::Vector3d& p, ClosestPoint* best, double* best_d2) const;
  void TestTriangle(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, int32_t t,
                    const Eigen::Vector3d& p, ClosestPoint* best, double* best_d2) const;
  // the nearest-first traversal in W, from a hint and an initial bound best_d2
  void Search(const Eigen::Vector3d& p_W, int32_t hint, ClosestPoint* best, double* best_d2) const;
  ClosestPoint Finish(ClosestPoint local, const Eigen::Vector3d& p_local) const;

  std::vector<Eigen::Vector3d> vertices_, normals_;
  std::vector<std::array<uint32_t, 3>> triangles_;
  std::vector<Eigen::Vector3d> face_normals_;
  std::vector<Packed> packed_;  // the triangles, grouped by leaf
  std::vector<Node> nodes_;
  int depth_ = 0;
  Eigen::Isometry3d X_BW_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d X_WB_ = Eigen::Isometry3d::Identity();
};

// The nearest point of triangle (a, b, c) to p (exact, by Voronoi regions of the triangle).
Eigen::Vector3d ClosestPointOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c, Eigen::Vector3d* barycentric = nullptr);

}  // namespace avt::geometry
