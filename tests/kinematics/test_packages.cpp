// A robot description as ROS users have it: mesh URIs package://NAME/..., resolved through the
// cell's [packages] table or ROS_PACKAGE_PATH, and a clear error naming the package and where it
// was looked for.
#include <doctest/doctest.h>

#include <cstdlib>

#include "avt/base/error.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/visuals.h"
#include "test_support.h"

using avt::kinematics::PackagePaths;

namespace {
const std::filesystem::path kRos = avt::test::TestDataDir() / "kinematics/data/ros";
const std::filesystem::path kUrdf = kRos / "avt_test_arm/urdf/arm.urdf";
}  // namespace

TEST_CASE("package:// URIs resolve through the named folders, then the search path's packages") {
  const auto chain = avt::kinematics::Chain::FromUrdfFile(kUrdf, "base_link", "tool0");
  CHECK(chain.num_joints() == 4);
  // named in the cell ([packages] avt_test_arm = "...")
  PackagePaths named;
  named.named = {{"avt_test_arm", kRos / "avt_test_arm"}};
  auto visuals = avt::kinematics::LoadVisuals(kUrdf, chain, named);
  REQUIRE(visuals.size() == 3);
  CHECK(visuals[0].mesh == kRos / "avt_test_arm/meshes/base_zero_normals.stl");
  // found below a ROS_PACKAGE_PATH folder by its package.xml
  PackagePaths search;
  search.search = {kRos};
  visuals = avt::kinematics::LoadVisuals(kUrdf, chain, search);
  REQUIRE(visuals.size() == 3);
  for (const auto& v : visuals) CHECK(std::filesystem::exists(v.mesh));
  // the environment's ROS_PACKAGE_PATH, colon-separated
  setenv("ROS_PACKAGE_PATH", ("/nonexistent:" + kRos.string()).c_str(), 1);
  const PackagePaths env = PackagePaths::WithEnvironment({});
  unsetenv("ROS_PACKAGE_PATH");
  REQUIRE(env.search.size() == 2);
  CHECK(avt::kinematics::LoadVisuals(kUrdf, chain, env).size() == 3);
}

TEST_CASE("a package that is nowhere: the URDF, the link, the package and every place searched") {
  const auto chain = avt::kinematics::Chain::FromUrdfFile(kUrdf, "base_link", "tool0");
  PackagePaths none;
  none.named = {{"other_robot", kRos}};
  none.search = {"/nonexistent/ws/src"};
  try {
    avt::kinematics::LoadVisuals(kUrdf, chain, none);
    FAIL("no error");
  } catch (const avt::ConfigError& e) {
    const std::string what = e.what();
    INFO(what);
    CHECK(what.find("arm.urdf") != std::string::npos);
    CHECK(what.find("link base_link visual") != std::string::npos);
    CHECK(what.find("package 'avt_test_arm' of 'package://avt_test_arm/meshes/base_zero_normals.stl' not found") != std::string::npos);
    CHECK(what.find("other_robot") != std::string::npos);
    CHECK(what.find("/nonexistent/ws/src") != std::string::npos);
    CHECK(what.find("[packages]") != std::string::npos);
  }
  CHECK_THROWS_AS(avt::kinematics::ResolveMeshUri("package://", kUrdf, none, "x"), avt::ConfigError);
  CHECK_THROWS_AS(avt::kinematics::ResolveMeshUri("package://name_only", kUrdf, none, "x"), avt::ConfigError);
  // not a package URI: relative to the URDF, file:// absolute
  CHECK(avt::kinematics::ResolveMeshUri("../meshes/a.stl", kUrdf, none, "x") == kUrdf.parent_path() / "../meshes/a.stl");
  CHECK(avt::kinematics::ResolveMeshUri("file:///tmp/a.stl", kUrdf, none, "x") == "/tmp/a.stl");
}
