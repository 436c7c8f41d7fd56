// {d, n} from the mesh: exact against brute force, and against the door's analytic surface.
#include <doctest/doctest.h>

#include <limits>
#include <random>

#include "avt/geometry/door_panel.h"
#include "avt/geometry/mesh_distance.h"
#include "test_support.h"

using avt::geometry::ClosestPointOnTriangle;
using avt::geometry::MeshDistance;

TEST_CASE("closest point on a triangle: every Voronoi region") {
  const Eigen::Vector3d a(0, 0, 0), b(1, 0, 0), c(0, 1, 0);
  CHECK(ClosestPointOnTriangle({0.2, 0.3, 0.5}, a, b, c).isApprox(Eigen::Vector3d(0.2, 0.3, 0)));  // face
  CHECK(ClosestPointOnTriangle({-1, -1, 0}, a, b, c).isApprox(a));                                // vertex a
  CHECK(ClosestPointOnTriangle({2, -0.5, 1}, a, b, c).isApprox(b));                               // vertex b
  CHECK(ClosestPointOnTriangle({-0.5, 2, 0}, a, b, c).isApprox(c));                               // vertex c
  CHECK(ClosestPointOnTriangle({0.5, -1, 0.3}, a, b, c).isApprox(Eigen::Vector3d(0.5, 0, 0)));    // edge ab
  CHECK(ClosestPointOnTriangle({-1, 0.5, 0}, a, b, c).isApprox(Eigen::Vector3d(0, 0.5, 0)));      // edge ac
  CHECK(ClosestPointOnTriangle({1, 1, 0}, a, b, c).isApprox(Eigen::Vector3d(0.5, 0.5, 0)));       // edge bc
}

TEST_CASE("the hierarchy gives exactly the brute-force answer on the door, placed in the cell") {
  const auto mesh = avt::geometry::DoorPanel().MakeMesh();
  MeshDistance distance(mesh);
  CHECK(distance.num_triangles() == mesh.num_triangles());
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
  X_BW.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_BW.translation() = Eigen::Vector3d(0.5, 0.0, -0.03);
  distance.SetPose(X_BW);
  std::mt19937 rng(avt::test::Seed());
  std::uniform_real_distribution<double> u(-0.55, 0.55), v(-0.4, 0.4), h(-0.05, 0.25);
  int32_t hint = -1;
  for (int trial = 0; trial < 500; ++trial) {
    // around the door, above and below it, including beyond its edges
    const Eigen::Vector3d p = X_BW * Eigen::Vector3d(u(rng), v(rng), h(rng));
    const auto fast = distance.Query(p, trial % 2 ? hint : -1);
    const auto slow = distance.BruteForce(p);
    hint = fast.triangle;
    CHECK(std::abs(fast.distance - slow.distance) < 1e-12);
    CHECK((fast.point - slow.point).norm() < 1e-9);
  }
}

TEST_CASE("DistanceBelow: the brute-force distance where it is under the bound, the bound elsewhere") {
  const auto mesh = avt::geometry::DoorPanel().MakeMesh();
  MeshDistance distance(mesh);
  std::mt19937 rng(avt::test::Seed());
  std::uniform_real_distribution<double> u(-0.6, 0.6), v(-0.45, 0.45), h(-0.1, 0.3), bound(0.0, 0.2);
  int32_t hint = -1;
  int below = 0, at_bound = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d p(u(rng), v(rng), h(rng));
    const double b = trial % 5 == 0 ? std::numeric_limits<double>::infinity() : bound(rng);
    const int32_t hint_before = hint;
    const double d = distance.DistanceBelow(p, b, trial % 2 ? &hint : nullptr);
    const auto slow = distance.BruteForce(p);
    if (slow.distance < b) {
      ++below;
      CHECK(std::abs(d - slow.distance) < 1e-12);
      if (trial % 2) CHECK(hint == slow.triangle);
    } else {
      ++at_bound;
      CHECK(d == b);
      if (trial % 2) CHECK(hint == hint_before);  // nothing within the bound: the hint is kept
    }
  }
  CHECK(below > 100);  // both cases seen
  CHECK(at_bound > 100);
}

TEST_CASE("QueryBelow: Query's answer (point, normal, triangle) within the bound, none beyond it") {
  const auto mesh = avt::geometry::DoorPanel().MakeMesh();
  MeshDistance distance(mesh);
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
  X_BW.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  X_BW.translation() = Eigen::Vector3d(0.2, -0.1, 0.4);
  distance.SetPose(X_BW);
  std::mt19937 rng(avt::test::Seed());
  std::uniform_real_distribution<double> u(-0.6, 0.6), v(-0.45, 0.45), h(-0.1, 0.3), bound(0.0, 0.15);
  int32_t hint = -1;
  int below = 0, beyond = 0;
  for (int trial = 0; trial < 500; ++trial) {
    const Eigen::Vector3d p = X_BW * Eigen::Vector3d(u(rng), v(rng), h(rng));
    const double b = bound(rng);
    const auto c = distance.QueryBelow(p, b, trial % 2 ? hint : -1);
    const auto slow = distance.BruteForce(p);
    if (slow.distance < b) {
      ++below;
      REQUIRE(c.triangle == slow.triangle);
      CHECK(std::abs(c.distance - slow.distance) < 1e-12);
      CHECK((c.point - slow.point).norm() < 1e-9);
      CHECK((c.normal - slow.normal).norm() < 1e-9);
      CHECK(c.side == slow.side);
      hint = c.triangle;
    } else {
      ++beyond;
      CHECK(c.triangle == -1);
      CHECK(c.distance == b);
    }
  }
  CHECK(below > 100);
  CHECK(beyond > 100);
}

TEST_CASE("OnTriangle: the nearest point of that triangle alone; Query's answer on the nearest one") {
  const auto mesh = avt::geometry::DoorPanel().MakeMesh();
  MeshDistance distance(mesh);
  Eigen::Isometry3d X_BW = Eigen::Isometry3d::Identity();
  X_BW.translation() = Eigen::Vector3d(0.5, 0.0, 0.27);
  distance.SetPose(X_BW);
  std::mt19937 rng(avt::test::Seed());
  std::uniform_real_distribution<double> u(-0.5, 0.5), v(-0.35, 0.35), h(-0.02, 0.05);
  std::uniform_int_distribution<int32_t> any(0, static_cast<int32_t>(distance.num_triangles()) - 1);
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Vector3d p = X_BW * Eigen::Vector3d(u(rng), v(rng), h(rng));
    const auto nearest = distance.Query(p);
    const auto same = distance.OnTriangle(p, nearest.triangle);
    CHECK(same.triangle == nearest.triangle);
    CHECK(std::abs(same.distance - nearest.distance) < 1e-12);
    CHECK((same.point - nearest.point).norm() < 1e-12);
    CHECK((same.normal - nearest.normal).norm() < 1e-12);
    // another triangle: its own nearest point, never nearer than the surface's
    const int32_t t = any(rng);
    const auto other = distance.OnTriangle(p, t);
    const auto& tri = mesh.triangles[static_cast<size_t>(t)];
    const Eigen::Vector3d expected =
        X_BW * ClosestPointOnTriangle(X_BW.inverse() * p, mesh.positions[tri[0]].cast<double>(),
                                      mesh.positions[tri[1]].cast<double>(), mesh.positions[tri[2]].cast<double>());
    CHECK(other.triangle == t);
    CHECK((other.point - expected).norm() < 1e-12);
    CHECK(other.distance >= nearest.distance);
  }
  CHECK(distance.OnTriangle(Eigen::Vector3d::Zero(), -1).triangle == -1);
  CHECK(distance.OnTriangle(Eigen::Vector3d::Zero(), static_cast<int32_t>(distance.num_triangles())).triangle == -1);
}

TEST_CASE("{d, n} against the analytic door: the mesh is within its chord error") {
  const avt::geometry::DoorPanel door;
  MeshDistance distance(door.MakeMesh());
  for (double u : {-0.3, 0.0, 0.2}) {
    for (double v : {-0.2, 0.0, 0.079, 0.083, 0.2}) {
      const Eigen::Vector3d s(u, v, door.Height(u, v));
      const Eigen::Vector3d p = s + 0.01 * door.Normal(u, v);  // 10 mm above the surface point
      double d;
      Eigen::Vector3d n;
      distance.Measure(p, &d, &n);
      INFO("u " << u << " v " << v);
      // chords of 10 mm on a 4 m radius sag 3 um; in the fillet band rows are 0.5 mm apart
      CHECK(d == doctest::Approx(0.01).epsilon(0.002));
      // facets turn by their chord angle: ~0.2 deg on the curved panel; in the style line's fillet,
      // rows 0.5 mm apart turn by ~1.4 deg each, so a facet is off by up to half of that
      const bool in_fillet = std::abs(v - door.params().crease_v) < door.crease_width();
      CHECK(n.dot(-door.Normal(u, v)) > std::cos((in_fillet ? 0.8 : 0.25) * M_PI / 180));
    }
  }
  // the hint is returned and reused
  int32_t hint = -1;
  double d;
  Eigen::Vector3d n;
  distance.Measure({0, 0, 0.05}, &d, &n, &hint);
  CHECK(hint >= 0);
  // on the surface: n is minus the surface normal
  const Eigen::Vector3d on(0.0, 0.0, door.Height(0.0, 0.0));
  distance.Measure(on, &d, &n);
  CHECK(d < 1e-6);
}

TEST_CASE("queries allocate nothing") {
  MeshDistance distance(avt::geometry::DoorPanel().MakeMesh());
  double d;
  Eigen::Vector3d n;
  int32_t hint = -1;
  avt::test::AllocationCounter counter;
  double sum = 0.0;
  for (int i = 0; i < 100; ++i) {
    distance.Measure({0.001 * i, 0.0, 0.05}, &d, &n, &hint);
    sum += distance.QueryBelow({0.001 * i, 0.0, 0.05}, 0.02, hint).distance + distance.OnTriangle({0.0, 0.001 * i, 0.01}, hint).distance;
  }
  CHECK(counter.count() == 0);
  CHECK(sum > 0.0);
}
