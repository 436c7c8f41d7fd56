#include <doctest/doctest.h>

#include "avt/haptics/mapping.h"

using namespace avt::haptics;

TEST_CASE("the map from the device to the robot: scale, rotation, anchor, and the zoom") {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  WorkspaceMapping m(R, 2.0);
  m.Anchor(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.5, 0.0, 0.4));
  // 1 cm along the device's x is 2 cm along B's y
  CHECK(m.ToRobot(Eigen::Vector3d(0.01, 0, 0)).isApprox(Eigen::Vector3d(0.5, 0.02, 0.4)));
  CHECK(m.ToDevice(m.ToRobot(Eigen::Vector3d(0.01, -0.02, 0.03))).isApprox(Eigen::Vector3d(0.01, -0.02, 0.03)));
  // forces are rotated, not scaled
  CHECK(m.ForceToDevice(Eigen::Vector3d(0, 1.0, 0)).isApprox(Eigen::Vector3d(1.0, 0, 0)));
  // zooming in 4x: the stylus keeps its spot, and then moves the tool 4x less
  const Eigen::Vector3d p(0.02, 0.01, -0.01);
  const Eigen::Vector3d before = m.ToRobot(p);
  m.SetZoom(4.0, p);
  CHECK(m.ToRobot(p).isApprox(before));
  CHECK(m.motion_scale() == doctest::Approx(0.5));
  CHECK((m.ToRobot(p + Eigen::Vector3d(0.01, 0, 0)) - before).norm() == doctest::Approx(0.005));
  CHECK_THROWS(WorkspaceMapping(R, 0.0));
  CHECK_THROWS(WorkspaceMapping(2.0 * R, 1.0));
}

TEST_CASE("the velocity reduction bounds how fast the reference moves") {
  SpeedLimiter s(0.2);
  s.Reset(Eigen::Vector3d::Zero());
  s.SetFactor(0.25);  // 5 cm/s
  const Eigen::Vector3d target(0.1, 0, 0);
  for (int k = 0; k < 1000; ++k) s.Update(target, 0.001);  // 1 s
  CHECK(s.value().x() == doctest::Approx(0.05));
  s.SetFactor(1.0);
  for (int k = 0; k < 1000; ++k) s.Update(target, 0.001);
  CHECK(s.value().isApprox(target));
}
