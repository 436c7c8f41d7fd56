// Mesh files: what we write, assimp reads back; broken files give errors naming the file.
#include <doctest/doctest.h>

#include <fstream>

#include "avt/base/error.h"
#include "avt/geometry/mesh.h"
#include "test_support.h"

using avt::geometry::LoadMesh;
using avt::geometry::Mesh;

TEST_CASE("a box and a cylinder are closed, outward-facing solids") {
  for (const Mesh& m : {avt::geometry::MakeBox({0.2, 0.3, 0.4}),
                        avt::geometry::MakeCylinder({0, 0, 0}, {0, 0, 0.5}, 0.1, 24)}) {
    // divergence theorem: the signed volume is positive only if every face points outward
    double volume = 0;
    for (const auto& t : m.triangles) {
      volume += m.positions[t[0]].cast<double>().dot(
                    m.positions[t[1]].cast<double>().cross(m.positions[t[2]].cast<double>())) / 6.0;
    }
    CHECK(volume > 0);
  }
  const auto box = avt::geometry::MakeBox({0.2, 0.3, 0.4});
  double volume = 0;
  for (const auto& t : box.triangles) {
    volume += box.positions[t[0]].cast<double>().dot(
                  box.positions[t[1]].cast<double>().cross(box.positions[t[2]].cast<double>())) / 6.0;
  }
  CHECK(volume == doctest::Approx(0.2 * 0.3 * 0.4).epsilon(1e-6));
}

TEST_CASE("OBJ written here loads through assimp with the same triangles") {
  const auto dir = avt::test::ScratchDir("mesh_io");
  const Mesh cylinder = avt::geometry::MakeCylinder({0, 0, 0}, {0.1, 0.2, 0.3}, 0.05, 16);
  avt::geometry::WriteObj(cylinder, dir / "c.obj", "test");
  const Mesh loaded = LoadMesh(dir / "c.obj");
  CHECK(loaded.num_triangles() == cylinder.num_triangles());
  CHECK((loaded.Bounds().min() - cylinder.Bounds().min()).norm() < 1e-5);
  CHECK((loaded.Bounds().max() - cylinder.Bounds().max()).norm() < 1e-5);
}

TEST_CASE("a missing or broken mesh file names the file") {
  const auto dir = avt::test::ScratchDir("mesh_io_bad");
  try {
    LoadMesh(dir / "missing.obj");
    FAIL("no error");
  } catch (const avt::ConfigError& e) {
    CHECK(e.file() == (dir / "missing.obj").string());
  }
  std::ofstream(dir / "garbage.stl") << "solid x\n facet normal 0 0 1\n outer loop\n vertex 0 0\n";
  try {
    LoadMesh(dir / "garbage.stl");
    FAIL("no error");
  } catch (const avt::ConfigError& e) {
    CHECK(e.file() == (dir / "garbage.stl").string());
    CHECK(std::string(e.what()).find("cannot load the mesh") != std::string::npos);
  }
}

TEST_CASE("a mesh of only zero-area triangles is refused (it has no surface to measure)") {
  const auto dir = avt::test::ScratchDir("mesh_io_degenerate");
  std::ofstream(dir / "flat.obj") << "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 0 0\nf 1 2 3\nf 1 4 2\n";
  CHECK_THROWS_WITH_AS(LoadMesh(dir / "flat.obj"), doctest::Contains("no triangle of non-zero area"), avt::ConfigError);
  CHECK_THROWS_WITH_AS(LoadMesh(dir), doctest::Contains("found a folder"), avt::ConfigError);
  CHECK_THROWS_WITH_AS(LoadMesh("/dev/zero"), doctest::Contains("found a character device"), avt::ConfigError);
}

namespace {

const std::filesystem::path kRosMeshes = avt::test::TestDataDir() / "kinematics/data/ros/avt_test_arm/meshes";

Eigen::Vector3f Extent(const Mesh& m) {
  Eigen::Vector3f lo = m.positions[0], hi = m.positions[0];
  for (const auto& p : m.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return hi - lo;
}

}  // namespace

TEST_CASE("COLLADA: the file's up axis is honoured, a Z_UP mesh used as authored (ROS robots' meshes)") {
  // the same 0.06 x 0.06 x 0.30 box, written Z-up and Y-up: both long along z (assimp alone turns
  // a Z_UP file 90 deg about x, to its own Y-up: the exploded arm of issue 20)
  for (const char* file : {"upper_z_up.dae", "upper_y_up.dae"}) {
    INFO(file);
    const Mesh m = LoadMesh(kRosMeshes / file);
    const Eigen::Vector3f e = Extent(m);
    CHECK(e.x() == doctest::Approx(0.06f).epsilon(1e-4));
    CHECK(e.y() == doctest::Approx(0.06f).epsilon(1e-4));
    CHECK(e.z() == doctest::Approx(0.30f).epsilon(1e-4));
    float z_min = 1e9f;
    for (const auto& p : m.positions) z_min = std::min(z_min, p.z());
    CHECK(z_min == doctest::Approx(0.0f).epsilon(1e-4));  // from the joint up, not down
  }
}

TEST_CASE("an STL whose facet normals are all zero gets normals: unit, pointing out of the solid") {
  const Mesh m = LoadMesh(kRosMeshes / "base_zero_normals.stl");
  REQUIRE(m.normals.size() == m.positions.size());
  Eigen::Vector3f centre = Eigen::Vector3f::Zero();
  for (const auto& p : m.positions) centre += p;
  centre /= static_cast<float>(m.positions.size());
  for (const auto& t : m.triangles) {
    const Eigen::Vector3f a = m.positions[t[0]], b = m.positions[t[1]], c = m.positions[t[2]];
    const Eigen::Vector3f face = (b - a).cross(c - a).normalized();
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3f& n = m.normals[t[k]];
      CHECK(n.norm() == doctest::Approx(1.0f).epsilon(1e-4));
      CHECK(n.dot(face) > 0.99f);  // flat: the face's own normal (a box has sharp edges)
    }
    CHECK(face.dot((a + b + c) / 3.0f - centre) > 0.0f);  // outward
  }
}
