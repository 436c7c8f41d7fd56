#include <cmath>
#include <random>
#include <vector>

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

TEST_CASE("FloorToInt is std::floor: negatives, integers, signed zeros, the neighbours of integers") {
  std::vector<double> values = {0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 1e-300, -1e-300, 123456789.0, -123456789.0, 4e15, -4e15};
  for (const double v : {3.0, -3.0, 1e6, -1e6}) {
    values.push_back(std::nextafter(v, 0.0));
    values.push_back(std::nextafter(v, 2.0 * v));
  }
  std::mt19937 rng(avt::test::Seed());
  std::uniform_real_distribution<double> u(-400.0, 400.0);
  for (int i = 0; i < 10000; ++i) values.push_back(u(rng));
  for (const double v : values) CHECK(avt::vision::FloorToInt(v) == static_cast<int64_t>(std::floor(v)));
}
