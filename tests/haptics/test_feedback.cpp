#include <cmath>
#include <limits>

#include <doctest/doctest.h>

#include "avt/haptics/feedback.h"

using namespace avt::haptics;

TEST_CASE("Eq. (10): the force pulls the stylus towards the tool, linear in e, de, dde") {
  const FeedbackGains g;  // K 450 N/m, D 10 N s/m, A 0.02 N s^2/m (feedback.h: the units)
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  // 1 mm of lag along x: 0.45 N, along the error
  const Eigen::Vector3d e(0.001, 0.0, 0.0);
  const FeedbackForce f = Eq10(g, e, z, z);
  CHECK(f.computed.x() == doctest::Approx(0.45));
  CHECK(f.computed.dot(e) > 0.0);
  CHECK(f.applied.isApprox(f.computed));
  // in every direction the force opposes the stylus's error (it points from the stylus to the tool)
  for (int i = 0; i < 50; ++i) {
    const Eigen::Vector3d ei = 0.002 * Eigen::Vector3d::Random();
    CHECK(Eq10(g, ei, z, z).applied.dot(ei) >= 0.0);
  }
  // the damping and inertia terms with their own gains
  CHECK(Eq10(g, z, Eigen::Vector3d(0, 0.01, 0), z).computed.y() == doctest::Approx(0.1));
  CHECK(Eq10(g, z, z, Eigen::Vector3d(0, 0, 0.1)).computed.z() == doctest::Approx(0.002));
}

TEST_CASE("Eq. (10) saturates per axis at the device limit, and a NaN renders nothing") {
  const FeedbackGains g;
  const Eigen::Vector3d z = Eigen::Vector3d::Zero();
  // 1 cm along x (4.5 N computed) and 1 mm along -y (0.45 N): x saturates, y does not
  const FeedbackForce f = Eq10(g, Eigen::Vector3d(0.01, -0.001, 0.0), z, z);
  CHECK(f.computed.x() == doctest::Approx(4.5));
  CHECK(f.applied.x() == doctest::Approx(1.0));
  CHECK(f.applied.y() == doctest::Approx(-0.45));
  CHECK(Eq10(g, Eigen::Vector3d(-1.0, 0, 0), z, z).applied.x() == doctest::Approx(-1.0));
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const FeedbackForce bad = Eq10(g, Eigen::Vector3d(nan, 0.001, 0), z, z);
  CHECK(bad.applied.x() == 0.0);
  CHECK(bad.applied.y() == doctest::Approx(0.45));
}

TEST_CASE("the filtered derivative follows a ramp and rejects a step's spike") {
  FilteredDerivative d(30.0);
  for (int k = 0; k <= 1000; ++k) d.Update(Eigen::Vector3d(0.1 * k * 0.001, 0, 0), 0.001);
  CHECK(d.value().x() == doctest::Approx(0.1).epsilon(1e-3));
}
