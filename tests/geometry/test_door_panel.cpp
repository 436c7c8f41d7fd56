// The generated car door has the shape the controller issues describe.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "avt/geometry/door_panel.h"

using avt::geometry::DoorPanel;

TEST_CASE("door panel: size, curvature and every vertex on the analytic surface") {
  const DoorPanel door;
  const auto mesh = door.MakeMesh();
  const auto box = mesh.Bounds();
  CHECK(box.sizes().x() == doctest::Approx(0.90).epsilon(1e-6));
  CHECK(box.sizes().y() == doctest::Approx(0.60).epsilon(1e-6));
  // gently curved: the edges fall a few centimetres below the middle
  CHECK(box.sizes().z() > 0.03);
  CHECK(box.sizes().z() < 0.12);
  REQUIRE(mesh.normals.size() == mesh.positions.size());
  for (size_t i = 0; i < mesh.positions.size(); ++i) {
    const auto& p = mesh.positions[i];
    // float storage: 1e-6 m is ~10x the rounding at 0.5 m
    CHECK(std::abs(p.z() - door.Height(p.x(), p.y())) < 1e-6);
    CHECK((mesh.normals[i].cast<double>() - door.Normal(p.x(), p.y())).norm() < 1e-6);
  }
  // triangles face outward (+z), as the normals do
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f n =
        (mesh.positions[t[1]] - mesh.positions[t[0]]).cross(mesh.positions[t[2]] - mesh.positions[t[0]]);
    REQUIRE(n.z() > 0);
  }
}

TEST_CASE("door panel: the style line turns the normal by 17 deg over a 20 mm fillet") {
  const DoorPanel door;
  const auto& p = door.params();
  const double half = 0.5 * door.crease_width();
  const auto below = door.Normal(0.0, p.crease_v - half - 1e-9);
  const auto above = door.Normal(0.0, p.crease_v + half + 1e-9);
  const double turn = std::acos(below.dot(above)) * 180.0 / std::numbers::pi;
  // 17 deg from the style line, less what the convex base curvature turns back over the band
  const double base_turn = (std::atan((p.crease_v + half) / p.radius_v) -
                            std::atan((p.crease_v - half) / p.radius_v)) * 180.0 / std::numbers::pi;
  CHECK(base_turn < 0.25);
  CHECK(turn == doctest::Approx(17.0 - base_turn).epsilon(1e-3));
  // width of the fillet band: r * turn = 20 mm * 0.297 rad = 5.9 mm
  CHECK(door.crease_width() == doctest::Approx(0.020 * 17.0 * std::numbers::pi / 180.0));
  // concave seen from outside: the slope increases across the line
  CHECK(door.Gradient(0, p.crease_v + half).y() > door.Gradient(0, p.crease_v - half).y());
  // curvature radius at the centre of the band, from the height field: ~20 mm
  const double h = 1e-4, v = p.crease_v;
  const double d2 = (door.Height(0, v + h) - 2 * door.Height(0, v) + door.Height(0, v - h)) / (h * h);
  const double d1 = door.Gradient(0, v).y();
  const double radius = std::pow(1 + d1 * d1, 1.5) / d2;
  CHECK(radius == doctest::Approx(0.020).epsilon(0.1));
  // the mesh resolves the band with several rows of vertices
  const auto mesh = door.MakeMesh();
  int rows_in_band = 0;
  for (const auto& q : mesh.positions) {
    if (q.x() == mesh.positions[0].x() && std::abs(q.y() - v) < half) ++rows_in_band;
  }
  CHECK(rows_in_band >= 10);
}

TEST_CASE("door panel: the generator is deterministic") {
  const auto a = DoorPanel().MakeMesh();
  const auto b = DoorPanel().MakeMesh();
  REQUIRE(a.positions.size() == b.positions.size());
  CHECK(a.positions == b.positions);
  CHECK(a.triangles == b.triangles);
}

TEST_CASE("table: top at z = 0, standing 0.75 m") {
  const auto box = avt::geometry::MakeTable().Bounds();
  CHECK(box.max().z() == doctest::Approx(0.0).epsilon(1e-7));
  CHECK(box.min().z() == doctest::Approx(-0.75).epsilon(1e-6));
  CHECK(box.sizes().x() == doctest::Approx(1.2).epsilon(1e-6));
}
