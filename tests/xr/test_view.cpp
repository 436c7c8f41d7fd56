// The headset's geometry without a runtime: the asymmetric projection of an OpenXR field of view,
// and the cell's placement in the operator's space (zoom, recentering).
#include <cmath>

#include <doctest/doctest.h>

#include "avt/xr/view.h"

using avt::xr::CellPlacement;
using avt::xr::Fov;
using avt::xr::ProjectionFromFov;
using avt::xr::ProjectToPixel;

TEST_CASE("the projection of a field of view sends its four edges to the clip square's edges") {
  const Fov fov{-0.9f, 0.7f, 0.8f, -0.6f};  // asymmetric, as a headset's eye is
  const Eigen::Matrix4f P = ProjectionFromFov(fov, 0.05f, 50.0f);
  auto ndc = [&](const Eigen::Vector3d& p) {
    const Eigen::Vector4d c = P.cast<double>() * p.homogeneous();
    return Eigen::Vector3d(c.x() / c.w(), c.y() / c.w(), c.z() / c.w());
  };
  const double z = -2.0;  // 2 m ahead
  CHECK(ndc({std::tan(-0.9) * 2.0, 0.0, z}).x() == doctest::Approx(-1.0).epsilon(1e-5));
  CHECK(ndc({std::tan(0.7) * 2.0, 0.0, z}).x() == doctest::Approx(1.0).epsilon(1e-5));
  CHECK(ndc({0.0, std::tan(0.8) * 2.0, z}).y() == doctest::Approx(1.0).epsilon(1e-5));
  CHECK(ndc({0.0, std::tan(-0.6) * 2.0, z}).y() == doctest::Approx(-1.0).epsilon(1e-5));
  // depth: the near plane at -1, the far plane at +1
  CHECK(ndc({0.0, 0.0, -0.05}).z() == doctest::Approx(-1.0).epsilon(1e-4));
  CHECK(ndc({0.0, 0.0, -50.0}).z() == doctest::Approx(1.0).epsilon(1e-4));
  // a symmetric field of view is the usual perspective
  const Eigen::Matrix4f S = ProjectionFromFov({-0.5f, 0.5f, 0.4f, -0.4f}, 0.1f, 10.0f);
  CHECK(S(0, 2) == doctest::Approx(0.0));
  CHECK(S(0, 0) == doctest::Approx(1.0 / std::tan(0.5)).epsilon(1e-5));
  CHECK(S(1, 1) == doctest::Approx(1.0 / std::tan(0.4)).epsilon(1e-5));
}

TEST_CASE("a point projects to the pixel its direction says; nothing behind the eye") {
  const Eigen::Matrix4f P = ProjectionFromFov({-0.785398f, 0.785398f, 0.785398f, -0.785398f}, 0.05f, 50.0f);
  Eigen::Vector2d px;
  REQUIRE(ProjectToPixel(P, {0.0, 0.0, -1.0}, 512, 512, &px));
  CHECK(px.x() == doctest::Approx(256.0));
  CHECK(px.y() == doctest::Approx(256.0));
  REQUIRE(ProjectToPixel(P, {0.5, 0.5, -1.0}, 512, 512, &px));  // 45 deg field: half way to the top-right corner
  CHECK(px.x() == doctest::Approx(384.0).epsilon(1e-4));
  CHECK(px.y() == doctest::Approx(128.0).epsilon(1e-4));
  CHECK_FALSE(ProjectToPixel(P, {0.0, 0.0, 1.0}, 512, 512, &px));
}

TEST_CASE("the cell's placement: level, the anchor before the head, scaled about it by the zoom") {
  CellPlacement c;
  c.anchor_B = Eigen::Vector3d(0.7, 0.1, 0.3);
  c.view_yaw = 0.0;
  c.Recenter(Eigen::Isometry3d::Identity());
  const Eigen::Affine3d X = c.X_LB();
  // the anchor 0.9 m ahead (-z) and 0.45 m below the head
  CHECK((X * c.anchor_B - Eigen::Vector3d(0, -0.45, -0.9)).norm() < 1e-12);
  // B's z is up, B's x is ahead: life size at zoom 1
  CHECK((X.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm() < 1e-12);
  CHECK((X.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, 0, -1)).norm() < 1e-12);
  // zoom 3: distances from the anchor three times as long, the anchor where it was
  c.zoom = 3.0;
  const Eigen::Affine3d X3 = c.X_LB();
  const Eigen::Vector3d p = c.anchor_B + Eigen::Vector3d(0.1, -0.05, 0.02);
  CHECK((X3 * c.anchor_B - X * c.anchor_B).norm() < 1e-12);
  CHECK((X3 * p - X3 * c.anchor_B).norm() == doctest::Approx(3.0 * (p - c.anchor_B).norm()));
  // recentering on a head turned 90 deg left and moved: the anchor ahead of it, the cell level
  Eigen::Isometry3d head = Eigen::Isometry3d::Identity();
  head.linear() = (Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()) * Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX())).toRotationMatrix();
  head.translation() = Eigen::Vector3d(0.2, 1.6, -0.3);
  c.zoom = 1.0;
  c.Recenter(head);
  const Eigen::Affine3d Xr = c.X_LB();
  // turned left: "ahead" is now -x; the head's pitch does not tilt the cell
  CHECK((Xr * c.anchor_B - (head.translation() + Eigen::Vector3d(-0.9, -0.45, 0.0))).norm() < 1e-9);
  CHECK((Xr.linear() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitY()).norm() < 1e-9);
  CHECK((Xr.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d(-1, 0, 0)).norm() < 1e-9);
}
