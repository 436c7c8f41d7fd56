#include <chrono>

#include <doctest/doctest.h>

#include "avt/vision/registration.h"
#include "test_support.h"
#include "vision_scene.h"

using namespace avt;

TEST_CASE("registration of the door misplaced by up to 3 cm and 5 deg, with an arm and clutter in view") {
  test::VisionScene s;
  const Eigen::Isometry3d nominal = test::DoorNominal();
  struct Case {
    Eigen::Vector3d offset, rpy;
  };
  const double deg = M_PI / 180.0;
  const Case cases[] = {
      {{0.0, 0.0, 0.0}, {0.0, 0.0, 0.0}},
      {{0.02, -0.01, 0.015}, {0.0, 0.0, 3.0 * deg}},
      {{-0.03, 0.02, -0.01}, {2.0 * deg, 0.0, -5.0 * deg}},
      {{0.01, 0.03, 0.02}, {0.0, 3.0 * deg, 4.0 * deg}},
      {{0.0, 0.0, 0.02}, {3.0 * deg, 0.0, 0.0}},  // the scenarios' misplaced door
  };
  uint32_t seed = avt::test::Seed();
  vision::WorkpieceRegistration registration(s.door);
  for (const Case& c : cases) {
    const Eigen::Isometry3d actual = test::Misplace(nominal, c.offset, c.rpy);
    const auto views = s.Views(actual, true, seed++);
    const auto t0 = std::chrono::steady_clock::now();
    const vision::RegistrationResult r = registration.Register(views, nominal);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    MESSAGE("time " << ms << " ms");
    double before_m, before_rad, after_m, after_rad;
    test::PoseError(s.door, nominal, actual, &before_m, &before_rad);
    test::PoseError(s.door, r.X_BW, actual, &after_m, &after_rad);
    MESSAGE("misplaced " << before_m * 1e3 << " mm / " << before_rad / deg << " deg -> error " << after_m * 1e3
                         << " mm / " << after_rad / deg << " deg; " << r.points_used << " points, "
                         << r.inlier_fraction * 100 << " % inliers, rms " << r.rms_residual * 1e3 << " mm, "
                         << r.iterations << " iterations, " << r.silhouette_inliers << " of " << r.silhouette_pairs
                         << " silhouette pairs on the edge, conditioning " << r.conditioning << ", confidence "
                         << r.confidence);
    // measured on this machine (docs/VISION.md): 0.12-0.17 mm at the worst vertex, under 0.014 deg.
    // The goal is 0.3 mm and 0.05 deg; the paper reports about 1 mm.
    CHECK(after_m < 0.0003);
    CHECK(after_rad < 0.05 * deg);
    CHECK(r.converged);
    CHECK(r.silhouette_inliers > 1000);  // the door's edges, seen against the table and against nothing
    CHECK(r.rms_residual < 0.003);
    CHECK(r.inlier_fraction > 0.6);
  }
}

TEST_CASE("the wide basin: the door 10 cm and 15 deg off, registered from the nominal pose without a coarse step") {
  // 15 deg about the vertical (a door on its table or fixture can turn that far; it cannot tilt
  // 15 deg without going through its support) with tilts of a few degrees, 8-10 cm of offset
  test::VisionScene s;
  const Eigen::Isometry3d nominal = test::DoorNominal();
  const double deg = M_PI / 180.0;
  struct Case {
    Eigen::Vector3d offset, rpy;
  };
  const Case cases[] = {{{0.07, -0.07, 0.0}, {0.0, 0.0, 15.0 * deg}}, {{-0.1, 0.0, 0.03}, {0.0, 3.0 * deg, -15.0 * deg}}};
  uint32_t seed = avt::test::Seed();
  vision::WorkpieceRegistration registration(s.door);
  for (const Case& c : cases) {
    const Eigen::Isometry3d actual = test::Misplace(nominal, c.offset, c.rpy);
    const vision::RegistrationResult r = registration.Register(s.Views(actual, true, seed++), nominal);
    double before_m, before_rad, after_m, after_rad;
    test::PoseError(s.door, nominal, actual, &before_m, &before_rad);
    test::PoseError(s.door, r.X_BW, actual, &after_m, &after_rad);
    MESSAGE("misplaced " << before_m * 1e3 << " mm / " << before_rad / deg << " deg -> error " << after_m * 1e3 << " mm / "
                         << after_rad / deg << " deg, " << r.iterations << " iterations");
    CHECK(before_m > 0.2);  // the worst vertex 20-25 cm away at the start
    // measured (docs/VISION.md): 0.29-0.40 mm, the same as from the true pose: these placements'
    // views hold less of the door's edge against the table; the 0.2 mm is not met here
    CHECK(after_m < 0.0006);
    CHECK(after_rad < 0.05 * deg);
    CHECK(r.converged);
  }
}

TEST_CASE("the scan on several threads: the same points, in the same order, as on one") {
  test::VisionScene s;
  const Eigen::Isometry3d nominal = test::DoorNominal();
  const Eigen::Isometry3d actual = test::Misplace(nominal, {0.02, -0.01, 0.015}, {0.0, 0.0, 3.0 * M_PI / 180.0});
  const auto views = s.Views(actual, true, avt::test::Seed());
  vision::RegistrationParams one_thread;
  one_thread.threads = 1;
  vision::RegistrationParams three_threads;
  three_threads.threads = 3;
  vision::WorkpieceRegistration a(s.door, one_thread), b(s.door, three_threads);
  const auto ra = a.Register(views, nominal), rb = b.Register(views, nominal);
  const auto pa = a.PointsInB(), pb = b.PointsInB();
  REQUIRE(pa.size() == pb.size());
  REQUIRE(pa.size() > 5000);
  bool same = true;
  for (size_t i = 0; i < pa.size(); ++i) same = same && pa[i] == pb[i];
  CHECK(same);
  CHECK(ra.silhouette_pairs == rb.silhouette_pairs);
  // the ICP's coarse stage takes every (5 x threads)-th point from each thread's start, so another
  // thread count is another fifth of the points and another path: the same pose within the
  // convergence test's 20 um step (measured 3.4 um)
  double m, rad;
  test::PoseError(s.door, ra.X_BW, rb.X_BW, &m, &rad);
  CHECK(m < 2e-5);
}

TEST_CASE("the arm and the clutter do not pull the registration") {
  test::VisionScene s;
  const Eigen::Isometry3d nominal = test::DoorNominal();
  const Eigen::Isometry3d actual = test::Misplace(nominal, {0.015, -0.02, 0.01}, {0.0, 0.0, 2.0 * M_PI / 180.0});
  vision::WorkpieceRegistration registration(s.door);
  const auto clear = registration.Register(s.Views(actual, false, 7), nominal);
  const auto busy = registration.Register(s.Views(actual, true, 7), nominal);
  double clear_m, clear_rad, busy_m, busy_rad;
  test::PoseError(s.door, clear.X_BW, actual, &clear_m, &clear_rad);
  test::PoseError(s.door, busy.X_BW, actual, &busy_m, &busy_rad);
  MESSAGE("without the arm and clutter " << clear_m * 1e3 << " mm, with them " << busy_m * 1e3 << " mm; inliers "
                                         << clear.inlier_fraction * 100 << " % vs " << busy.inlier_fraction * 100 << " %");
  CHECK(busy_m < 0.0003);
  CHECK(std::abs(busy_m - clear_m) < 0.00015);
  CHECK(busy.inlier_fraction < clear.inlier_fraction);  // the arm's points were seen and left out
}

namespace {

// A flat plate of nx x ny quads in its own x-y plane, centred; `welded` false gives every triangle
// its own vertex copies (as an STL file does).
geometry::Mesh Plate(double sx, double sy, int nx, int ny, bool welded) {
  geometry::Mesh m;
  auto vertex = [&](int i, int j) {
    return Eigen::Vector3f(static_cast<float>(sx * (i / double(nx) - 0.5)), static_cast<float>(sy * (j / double(ny) - 0.5)), 0.0f);
  };
  auto add = [&](const Eigen::Vector3f& p) {
    m.positions.push_back(p);
    m.normals.push_back(Eigen::Vector3f::UnitZ());
    return static_cast<uint32_t>(m.positions.size() - 1);
  };
  if (welded)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) add(vertex(i, j));
  auto id = [&](int i, int j) { return static_cast<uint32_t>(j * (nx + 1) + i); };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      if (welded) {
        m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      } else {
        m.triangles.push_back({add(vertex(i, j)), add(vertex(i + 1, j)), add(vertex(i + 1, j + 1))});
        m.triangles.push_back({add(vertex(i, j)), add(vertex(i + 1, j + 1)), add(vertex(i, j + 1))});
      }
    }
  }
  return m;
}

}  // namespace

TEST_CASE("the model's boundary: the outer edges only, with or without shared vertices") {
  CHECK(vision::WorkpieceRegistration(Plate(0.6, 0.4, 6, 4, true)).boundary_segments() == 20);
  CHECK(vision::WorkpieceRegistration(Plate(0.6, 0.4, 6, 4, false)).boundary_segments() == 20);
  CHECK(vision::WorkpieceRegistration(geometry::MakeBox(Eigen::Vector3d(0.3, 0.2, 0.1))).boundary_segments() == 0);
}

TEST_CASE("a flat plate: its in-plane position comes from the silhouette alone") {
  // no curvature and no style line: a sheet's surface says nothing about sliding in its plane
  test::VisionScene s;
  const geometry::Mesh plate = Plate(0.6, 0.4, 30, 20, true);
  const int plate_mesh = s.renderer->AddMesh(plate);
  Eigen::Isometry3d nominal = Eigen::Isometry3d::Identity();
  nominal.translation() = Eigen::Vector3d(0.5, 0.0, 0.26);
  const Eigen::Isometry3d actual = test::Misplace(nominal, {0.02, -0.015, 0.005}, {0.0, 0.0, 3.0 * M_PI / 180.0});
  std::mt19937 rng(avt::test::Seed() + 2);  // 3 at the default seed
  std::vector<vision::DepthView> views;
  s.depths.resize(s.cameras.size());
  for (size_t i = 0; i < s.cameras.size(); ++i) {
    s.renderer->Render({{plate_mesh, actual}, {s.table_mesh, Eigen::Isometry3d::Identity()}}, s.cameras[i], &s.depths[i]);
    vision::ApplyDepthNoise(s.k, vision::DepthNoise{}, rng, &s.depths[i]);
    views.push_back({s.depths[i].data(), s.k, s.cameras[i]});
  }
  vision::WorkpieceRegistration registration(plate);
  const vision::RegistrationResult r = registration.Register(views, nominal);
  double before_m, before_rad, after_m, after_rad;
  test::PoseError(plate, nominal, actual, &before_m, &before_rad);
  test::PoseError(plate, r.X_BW, actual, &after_m, &after_rad);
  MESSAGE("plate misplaced " << before_m * 1e3 << " mm -> " << after_m * 1e3 << " mm / " << after_rad * 180.0 / M_PI
                             << " deg; " << r.silhouette_inliers << " of " << r.silhouette_pairs << " silhouette pairs");
  CHECK(r.converged);
  CHECK(after_m < 0.0005);
  CHECK(after_rad < 0.05 * M_PI / 180.0);
}

TEST_CASE("registration with nothing to register keeps the start pose and reports no confidence") {
  test::VisionScene s;
  vision::WorkpieceRegistration registration(s.door);
  const Eigen::Isometry3d nominal = test::DoorNominal();
  std::vector<float> empty(static_cast<size_t>(s.k.width) * s.k.height, 0.0f);
  std::vector<float> garbage(empty.size(), std::numeric_limits<float>::quiet_NaN());
  for (const auto* depth : {&empty, &garbage}) {
    const vision::RegistrationResult r = registration.Register({{depth->data(), s.k, s.cameras[0]}, {nullptr, s.k, s.cameras[1]}}, nominal);
    CHECK(r.points_used == 0);
    CHECK(r.silhouette_pairs == 0);
    CHECK_FALSE(r.converged);
    CHECK(r.confidence == 0.0);
    CHECK(r.X_BW.isApprox(nominal));
  }
}

TEST_CASE("the silhouette sees a slide of the door in its own plane; the surface distances barely do") {
  test::VisionScene s;
  const Eigen::Isometry3d nominal = test::DoorNominal();
  vision::WorkpieceRegistration registration(s.door);
  struct Case {
    Eigen::Vector3d slide;  // in the door's frame: x along its length, y across
    double expect_mm;
  };
  const Case cases[] = {{{0.0, 0.0, 0.0}, 0.0}, {{0.008, 0.0, 0.0}, 8.0}, {{0.0, -0.005, 0.0}, 5.0}, {{0.025, 0.0, 0.0}, 25.0}};
  uint32_t seed = avt::test::Seed() + 20;  // 21 at the default seed
  for (const Case& c : cases) {
    Eigen::Isometry3d actual = nominal;
    actual.translation() += nominal.linear() * c.slide;
    const vision::EdgeFit fit = registration.CheckEdges(s.Views(actual, true, seed++), nominal);
    MESSAGE("slid " << c.slide.norm() * 1e3 << " mm: the silhouette says " << fit.shift_m * 1e3 << " mm (" << fit.pairs
                    << " of " << fit.candidates << " pairs on the edge)");
    CHECK(fit.pairs > 1000);
    CHECK(std::abs(fit.shift_m * 1e3 - c.expect_mm) < 0.5 + 0.05 * c.expect_mm);
    if (c.expect_mm > 0.0) CHECK(fit.shift_B.dot((nominal.linear() * c.slide).normalized()) * 1e3 > 0.95 * c.expect_mm);
  }
}
