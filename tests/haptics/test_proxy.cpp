#include <doctest/doctest.h>

#include "avt/geometry/mesh.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/haptics/proxy.h"

using namespace avt;

TEST_CASE("the god-object stays on the surface, slides along it, and never pops through a thin plate") {
  // a 2 mm plate, its top face at z = 0
  const geometry::MeshDistance plate(geometry::MakeBox(Eigen::Vector3d(0.4, 0.4, 0.002),
                                                       Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.001))));
  haptics::GodObjectProxy proxy(&plate);
  proxy.Reset(Eigen::Vector3d(0, 0, 0.02));
  CHECK_FALSE(proxy.in_contact());
  // push down 1 mm per step, 3 cm deep: far past the plate's bottom face
  Eigen::Vector3d goal(0, 0, 0.02);
  for (int k = 0; k < 50; ++k) {
    goal.z() -= 0.001;
    proxy.Update(goal);
    if (goal.z() < 0.0) {
      CHECK(proxy.in_contact());
      CHECK(proxy.proxy().z() == doctest::Approx(0.0).epsilon(1e-9));
      CHECK(proxy.penetration() == doctest::Approx(-goal.z()));
      CHECK(proxy.normal().z() == doctest::Approx(1.0));
    }
  }
  // slide sideways while deep: the proxy follows along the surface
  for (int k = 0; k < 50; ++k) {
    goal.x() += 0.001;
    proxy.Update(goal);
  }
  CHECK(proxy.proxy().x() == doctest::Approx(0.05));
  CHECK(proxy.proxy().z() == doctest::Approx(0.0).epsilon(1e-9));
  // and lifting out frees it
  goal.z() = 0.01;
  proxy.Update(goal);
  CHECK_FALSE(proxy.in_contact());
  CHECK(proxy.proxy().isApprox(goal));
}

TEST_CASE("over an edge the proxy goes round the corner") {
  const geometry::MeshDistance block(geometry::MakeBox(Eigen::Vector3d(0.1, 0.1, 0.1),
                                                       Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.05))));
  haptics::GodObjectProxy proxy(&block);
  Eigen::Vector3d goal(0.0, 0.0, 0.01);
  proxy.Reset(goal);
  goal.z() = -0.002;
  proxy.Update(goal);
  CHECK(proxy.in_contact());
  // slide to the +x edge (x = 0.05) and past it, staying 2 mm deep
  for (int k = 0; k < 80; ++k) {
    goal.x() += 0.001;
    proxy.Update(goal);
    if (proxy.in_contact()) CHECK(proxy.proxy().z() >= -1e-9);  // on the top face, never inside
    if (goal.x() < 0.0495) CHECK(proxy.in_contact());
  }
  CHECK_FALSE(proxy.in_contact());  // past the edge, the goal is in free space beside the block
}
