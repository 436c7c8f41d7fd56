// The stored assets are what the generator makes, and every file the URDF names loads.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>

#include "avt/app/assets.h"
#include "avt/geometry/mesh.h"
#include "test_support.h"

namespace {
std::string Read(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST_CASE("the stored meshes are byte-identical to a fresh generation") {
  const auto dir = avt::test::ScratchDir("assets");
  const auto files = avt::app::GenerateAssets(dir);
  CHECK(files.size() == 10);
  for (const auto& file : files) {
    INFO(file.string() << " differs from a fresh generation: run `build/bin/avteleop generate-assets`");
    CHECK(Read(dir / file) == Read(avt::test::SourceDir() / "assets" / file));
  }
}

TEST_CASE("every mesh the KR6 URDF names exists and loads through assimp") {
  const auto urdf_dir = avt::test::SourceDir() / "assets/robots/kr6r900sixx";
  const std::string urdf = Read(urdf_dir / "kr6r900sixx.urdf");
  int meshes = 0;
  for (size_t at = urdf.find("filename=\""); at != std::string::npos; at = urdf.find("filename=\"", at + 1)) {
    const auto start = at + 10;
    const auto name = urdf.substr(start, urdf.find('"', start) - start);
    const auto mesh = avt::geometry::LoadMesh(urdf_dir / name);
    CHECK(mesh.num_triangles() > 10);
    ++meshes;
  }
  CHECK(meshes == 8);
  const auto door = avt::geometry::LoadMesh(avt::test::SourceDir() / "assets/workpieces/door_panel.obj");
  CHECK(door.Bounds().sizes().x() == doctest::Approx(0.9).epsilon(1e-4));
  CHECK(door.normals.size() == door.positions.size());
}
