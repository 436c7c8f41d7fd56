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
