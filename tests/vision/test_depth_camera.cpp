#include <cmath>

#include <doctest/doctest.h>

#include "test_support.h"
#include "vision_scene.h"

using namespace avt;

TEST_CASE("a rendered depth image back-projects onto the surface it saw") {
  test::VisionScene s;
  // a flat plate 1.0 m in front of a camera looking straight down
  const int plate = s.renderer->AddMesh(geometry::MakeBox(Eigen::Vector3d(2.0, 2.0, 0.01),
                                                          Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.005))));
  const Eigen::Isometry3d X_BC = vision::LookAt(Eigen::Vector3d(0.1, 0.2, 1.0), Eigen::Vector3d(0.1, 0.2, 0.0), Eigen::Vector3d::UnitY());
  std::vector<float> depth;
  s.renderer->Render({{plate, Eigen::Isometry3d::Identity()}}, X_BC, &depth);
  CHECK(depth[240 * 640 + 320] == doctest::Approx(1.0).epsilon(1e-4));
  std::vector<Eigen::Vector3d> cloud;
  vision::BackProject(depth, s.k, X_BC, 4, &cloud);
  REQUIRE(cloud.size() > 15000);
  double worst = 0.0;
  for (const auto& p : cloud) worst = std::max(worst, std::abs(p.z()));
  MESSAGE("flat plate at 1 m: " << cloud.size() << " points, max |z| " << worst * 1e3 << " mm");
  CHECK(worst < 2e-4);
}

TEST_CASE("the Kinect v1 noise: axial sigma grows with depth as measured, out-of-range pixels are invalid") {
  const vision::CameraIntrinsics k = vision::KinectV1();
  std::mt19937 rng(avt::test::Seed());
  for (const double z : {0.8, 1.2, 2.0}) {
    std::vector<float> depth(static_cast<size_t>(k.width) * k.height, static_cast<float>(z));
    vision::DepthNoise noise;
    noise.lateral_px = 0.0;
    noise.dropout = 0.0;
    vision::ApplyDepthNoise(k, noise, rng, &depth);
    double sum = 0, sum2 = 0;
    for (float d : depth) {
      sum += d - z;
      sum2 += (d - z) * (d - z);
    }
    const double n = static_cast<double>(depth.size());
    const double sigma = std::sqrt(sum2 / n - (sum / n) * (sum / n));
    const double expected = 0.0012 + 0.0019 * (z - 0.4) * (z - 0.4);
    MESSAGE("z " << z << " m: sigma " << sigma * 1e3 << " mm (model " << expected * 1e3 << " mm)");
    CHECK(sigma == doctest::Approx(expected).epsilon(0.02));
  }
  std::vector<float> far(static_cast<size_t>(k.width) * k.height, 5.0f);
  vision::ApplyDepthNoise(k, {}, rng, &far);
  for (float d : far) REQUIRE(d == 0.0f);
}
