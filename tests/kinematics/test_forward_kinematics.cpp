// Forward kinematics against poses computed by hand from the URDFs' numbers.
#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "avt/kinematics/rpy.h"
#include "kinematics_fixtures.h"

using avt::kinematics::JointVector;
using Eigen::Vector3d;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

JointVector Q(std::initializer_list<double> degrees) {
  JointVector q(static_cast<Eigen::Index>(degrees.size()));
  int i = 0;
  for (double d : degrees) q[i++] = d * kDeg;
  return q;
}

void CheckPosition(const Eigen::Isometry3d& X, const Vector3d& expected) {
  // the URDF numbers are exact to 1e-6 m; the sums below are exact
  CHECK((X.translation() - expected).norm() < 1e-9);
}

}  // namespace

TEST_CASE("KR6: chain, joint order and limits come from the URDF") {
  const auto kr6 = avt::test::Kr6();
  REQUIRE(kr6.num_joints() == 6);
  const char* names[] = {"a1", "a2", "a3", "a4", "a5", "a6"};
  const double lower[] = {-170, -190, -120, -185, -120, -350};
  const double upper[] = {170, 45, 156, 185, 120, 350};
  const double speed[] = {360, 300, 360, 381, 388, 615};
  for (int i = 0; i < 6; ++i) {
    CHECK(kr6.joint(i).name == names[i]);
    CHECK(kr6.joint(i).lower == doctest::Approx(lower[i] * kDeg).epsilon(1e-6));
    CHECK(kr6.joint(i).upper == doctest::Approx(upper[i] * kDeg).epsilon(1e-6));
    CHECK(kr6.joint(i).velocity == doctest::Approx(speed[i] * kDeg).epsilon(1e-6));
  }
  CHECK(kr6.WithinPositionLimits(Q({0, -90, 90, 0, 90, 0})));
  CHECK_FALSE(kr6.WithinPositionLimits(Q({0, 50, 0, 0, 0, 0})));  // A2 max is +45
}

TEST_CASE("KR6: forward kinematics at hand-computed configurations") {
  const auto kr6 = avt::test::Kr6();
  const double tcp = 0.178;  // polisher_tcp along the flange's x axis

  SUBCASE("q = 0: arm stretched along +x, tool pointing along +x") {
    const auto X = kr6.ForwardKinematics(Q({0, 0, 0, 0, 0, 0}));
    CheckPosition(X, {0.025 + 0.455 + 0.420 + 0.080 + tcp, 0, 0.400 + 0.035});
    CHECK((X.linear().col(2) - Vector3d::UnitX()).norm() < 1e-12);
  }
  SUBCASE("A2 = -90: arm straight up") {
    const auto X = kr6.ForwardKinematics(Q({0, -90, 0, 0, 0, 0}));
    CheckPosition(X, {0.025 - 0.035, 0, 0.400 + 0.455 + 0.420 + 0.080 + tcp});
    CHECK((X.linear().col(2) - Vector3d::UnitZ()).norm() < 1e-12);
  }
  SUBCASE("home A2 = -90, A3 = 90, A5 = 90: tool pointing down") {
    const auto X = kr6.ForwardKinematics(Q({0, -90, 90, 0, 90, 0}));
    CheckPosition(X, {0.025 + 0.420, 0, 0.400 + 0.455 + 0.035 - 0.080 - tcp});
    CHECK((X.linear().col(2) + Vector3d::UnitZ()).norm() < 1e-12);
    // A6 spins the tool about its own axis: the TCP stays, the tool's x axis turns
    const auto X6 = kr6.ForwardKinematics(Q({0, -90, 90, 0, 90, 90}));
    CheckPosition(X6, X.translation());
    CHECK(std::abs(X6.linear().col(0).dot(X.linear().col(0))) < 1e-12);
  }
  SUBCASE("A1 = 90 turns about -z: the arm swings to -y") {
    const auto X = kr6.ForwardKinematics(Q({90, 0, 0, 0, 0, 0}));
    CheckPosition(X, {0, -(0.025 + 0.455 + 0.420 + 0.080 + tcp), 0.435});
  }
  SUBCASE("A4 = 90 turns the wrist about -x: A5 then bends in the x-y plane") {
    // A4 = 90 about -x takes link_5's y axis to -z, so A5 = 90 (about -z) points the flange to -y
    const auto X = kr6.ForwardKinematics(Q({0, 0, 0, 90, 90, 0}));
    CheckPosition(X, {0.025 + 0.455 + 0.420, -(0.080 + tcp), 0.435});
  }
}

TEST_CASE("seven-joint arm: forward kinematics at hand-computed configurations") {
  const auto arm = avt::test::SevenDof();
  REQUIRE(arm.num_joints() == 7);
  CHECK(arm.joint(2).type == avt::kinematics::JointType::kContinuous);
  CHECK(std::isinf(arm.joint(2).upper));

  const auto X0 = arm.ForwardKinematics(Q({0, 0, 0, 0, 0, 0, 0}));
  CheckPosition(X0, {0.09, 0, 0.88});
  CHECK((X0.linear().col(2) + Vector3d::UnitZ()).norm() < 1e-12);
  // the tip frame is turned -45 deg about its z: its x axis is the base x turned by -45 deg about -z
  CHECK((X0.linear().col(0) - Vector3d(std::sqrt(0.5), std::sqrt(0.5), 0)).norm() < 1e-12);

  const auto X1 = arm.ForwardKinematics(Q({90, 0, 0, 0, 0, 0, 0}));
  CheckPosition(X1, {0, 0.09, 0.88});
}

TEST_CASE("forward kinematics equals an independent composition of the URDF transforms") {
  // seven_dof.urdf typed in again, composed with plain 4x4 products
  const auto arm = avt::test::SevenDof();
  auto T = [](Vector3d xyz, Vector3d rpy) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = avt::kinematics::RotationFromRpy(rpy);
    M.topRightCorner<3, 1>() = xyz;
    return M;
  };
  auto Rz = [](double q) {
    Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
    M.topLeftCorner<3, 3>() = Eigen::AngleAxisd(q, Vector3d::UnitZ()).toRotationMatrix();
    return M;
  };
  const double h = std::numbers::pi / 2;
  std::mt19937 rng(avt::test::Seed());
  for (int trial = 0; trial < 20; ++trial) {
    const JointVector q = avt::test::RandomConfiguration(arm, rng);
    Eigen::Matrix4d M = T({0, 0, 0.30}, {0, 0, 0}) * Rz(q[0]) * T({0, 0, 0}, {-h, 0, 0}) * Rz(q[1]) *
                        T({0, -0.30, 0}, {h, 0, 0}) * Rz(q[2]) * T({0, 0, 0.05}, {0, 0, 0}) *
                        T({0.08, 0, 0}, {h, 0, 0}) * Rz(q[3]) * T({-0.08, 0.35, 0}, {-h, 0, 0}) *
                        Rz(q[4]) * T({0, 0, 0}, {h, 0, 0}) * Rz(q[5]) * T({0.09, 0, 0}, {h, 0, 0}) *
                        Rz(q[6]) * T({0, 0, 0.12}, {0, 0, -h / 2});
    CHECK((arm.ForwardKinematics(q).matrix() - M).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("roll/pitch/yaw round trip and the rate matrix") {
  std::mt19937 rng(avt::test::Seed());
  std::uniform_real_distribution<double> angle(-3.0, 3.0), pitch(-1.5, 1.5);
  for (int trial = 0; trial < 100; ++trial) {
    const Vector3d rpy(angle(rng), pitch(rng), angle(rng));
    CHECK((avt::kinematics::RpyFromRotation(avt::kinematics::RotationFromRpy(rpy)) - rpy).norm() < 1e-9);
  }
  // roll = pi, pitch = 0 is the tool pointing down: far from the singularity
  const auto R = avt::kinematics::RotationFromRpy({std::numbers::pi, 0, 0});
  CHECK((R.col(2) + Vector3d::UnitZ()).norm() < 1e-12);
  CHECK(std::abs(avt::kinematics::RpyRateMatrix({0.3, 0.2, 0.1}).determinant() - std::cos(0.2)) < 1e-12);
}

TEST_CASE("the tool axis: the KR6's polisher TCP points along A6; its link_6 frame (x out of the flange) does not") {
  const auto kr6 = avt::test::Kr6();
  avt::kinematics::JointVector home(6);
  home << 0.0, -std::numbers::pi / 2, std::numbers::pi / 2, 0.0, std::numbers::pi / 2, 0.0;
  CHECK(kr6.ToolAxisAngle(home) == doctest::Approx(0.0).epsilon(1e-9));
  const auto flange = avt::kinematics::Chain::FromUrdfFile(
      avt::test::SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf", "base_link", "link_6");
  CHECK(flange.ToolAxisAngle(home) == doctest::Approx(std::numbers::pi / 2));
  // a prismatic last joint has no axis to compare with
  const auto gantry = avt::test::Gantry();
  CHECK(std::isnan(gantry.ToolAxisAngle(avt::kinematics::JointVector::Zero(gantry.num_joints()))) ==
        (gantry.joint(gantry.num_joints() - 1).type == avt::kinematics::JointType::kPrismatic));
}
