// Non-modelled data: a Kinect v2 (the paper's fourth camera) sees the cell; the model is the
// robot at its joint state, the door and the table. An arm entering the workspace raises the
// intrusion warning; the modelled scene alone, frame after noisy frame, never does.
#include <algorithm>
#include <chrono>
#include <limits>
#include <memory>

#include <doctest/doctest.h>

#include "avt/kinematics/chain.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/kinematics/visuals.h"
#include "avt/vision/cell_vision.h"
#include "avt/vision/non_modelled.h"
#include "test_support.h"
#include "vision_scene.h"

using namespace avt;

namespace {

struct Cell {
  test::VisionScene s;
  vision::CameraIntrinsics k2 = vision::KinectV2();
  std::unique_ptr<render::DepthRenderer> v2;
  std::vector<render::DepthRenderer::Instance> modelled;  // what the model also has
  vision::ModelDistance model;
  std::vector<std::pair<geometry::Mesh, Eigen::Isometry3d>> others;  // the model but the door: links, table
  int arm = -1;
  // the model's distance by its definition, for reference: every object's exact nearest point,
  // no bounding boxes, hints or bounds
  std::vector<std::unique_ptr<geometry::MeshDistance>> reference;
  void Reference(const geometry::Mesh& mesh, const Eigen::Isometry3d& X_B) {
    reference.push_back(std::make_unique<geometry::MeshDistance>(mesh));
    reference.back()->SetPose(X_B);
  }
  double Truth(const Eigen::Vector3d& p) const {
    double d = std::numeric_limits<double>::infinity();
    for (const auto& object : reference) d = std::min(d, object->Query(p).distance);
    return d;
  }
  Eigen::Isometry3d X_BC = vision::LookAt(Eigen::Vector3d(1.6, 0.9, 1.3), Eigen::Vector3d(0.45, 0.0, 0.35));

  Cell() {
    v2 = std::make_unique<render::DepthRenderer>(k2);
    const auto urdf = avt::test::SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf";
    const auto chain = kinematics::Chain::FromUrdfFile(urdf, "base_link", "polisher_tcp", 6);
    const auto visuals = kinematics::LoadVisuals(urdf, chain);
    kinematics::JointVector q(6);
    q << 0.0, -1.5707963, 1.5707963, 0.0, 1.5707963, 0.0;
    std::vector<Eigen::Isometry3d> X_BV;
    kinematics::VisualPoses(chain, visuals, q, &X_BV);
    for (size_t i = 0; i < visuals.size(); ++i) {
      const geometry::Mesh mesh = geometry::LoadMesh(visuals[i].mesh);
      modelled.push_back({v2->AddMesh(mesh), X_BV[i]});
      model.Add(mesh, X_BV[i]);
      others.emplace_back(mesh, X_BV[i]);
    }
    const Eigen::Isometry3d door = test::DoorNominal();
    modelled.push_back({v2->AddMesh(s.door), door});
    model.Add(s.door, door);
    const geometry::Mesh table = geometry::MakeBox(Eigen::Vector3d(1.2, 0.8, 0.04),
                                                   Eigen::Isometry3d(Eigen::Translation3d(0.55, 0.0, 0.18)));
    modelled.push_back({v2->AddMesh(table), Eigen::Isometry3d::Identity()});
    model.Add(table);
    others.emplace_back(table, Eigen::Isometry3d::Identity());
    for (const auto& [mesh, X_B] : others) Reference(mesh, X_B);
    Reference(s.door, door);
    arm = v2->AddMesh(geometry::MakeCylinder(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.55, 0, 0), 0.045));
  }

  // One noisy frame; the arm (a forearm, 55 cm) reaching in from beyond the door's far side to
  // `reach` m past the workspace's edge (< 0: not in view).
  vision::Intrusion Frame(double reach, std::mt19937& rng) {
    std::vector<float> depth;
    Render(reach, rng, &depth);
    std::vector<Eigen::Vector3d> cloud;
    vision::BackProject(depth, k2, X_BC, 2, &cloud);
    return vision::DetectIntrusion(vision::VoxelDownsample(cloud, 0.01), model, {});
  }

  void Render(double reach, std::mt19937& rng, std::vector<float>* depth) {
    auto scene = modelled;
    if (reach > -1.0) {
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      X.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitZ()).toRotationMatrix();  // pointing -x
      X.translation() = Eigen::Vector3d(1.1 - reach + 0.55, 0.1, 0.45);
      scene.push_back({arm, X});
    }
    v2->Render(scene, X_BC, depth);
    vision::ApplyDepthNoise(k2, vision::DepthNoise{}, rng, depth);
  }
};

}  // namespace

TEST_CASE("an arm entering the workspace raises the intrusion warning; none before it enters") {
  Cell cell;
  std::mt19937 rng(avt::test::Seed() + 4);  // 5 at the default seed
  double first = -1.0;
  for (double reach = -0.3; reach <= 0.4; reach += 0.05) {
    const vision::Intrusion i = cell.Frame(reach < 0.0 ? -2.0 : reach, rng);
    if (reach < 0.0) CHECK_FALSE(i.detected);
    if (i.detected && first < 0.0) {
      first = reach;
      MESSAGE("detected with the arm " << reach * 100 << " cm into the workspace: " << i.largest_cluster
                                       << " points at (" << i.centre.transpose() << ")");
    }
  }
  CHECK(first >= 0.0);
  CHECK(first <= 0.10);  // within 10 cm of entering
}

TEST_CASE("the model distance with hints and bounds (the check's) is every object's nearest point, point for point") {
  Cell cell;
  std::mt19937 rng(avt::test::Seed() + 2);
  std::vector<float> depth;
  cell.Render(0.2, rng, &depth);  // the arm in view too: points far from every modelled surface
  std::vector<Eigen::Vector3d> cloud;
  vision::BackProject(depth, cell.k2, cell.X_BC, 2, &cloud);
  const auto voxels = vision::VoxelDownsample(cloud, 0.01);
  REQUIRE(voxels.size() > 1000);
  std::vector<int32_t> hints(static_cast<size_t>(cell.model.num_objects()), -1);
  double worst = 0.0, farthest = 0.0;
  for (const auto& p : voxels) {
    const double plain = cell.Truth(p);
    worst = std::max(worst, std::abs(cell.model.Distance(p, hints.data()) - plain));
    farthest = std::max(farthest, plain);
  }
  CHECK(worst < 1e-12);
  CHECK(farthest > 0.05);  // the arm's points are among them
}

TEST_CASE("no false alarm: 60 s of noisy frames of the modelled cell alone") {
  Cell cell;
  std::mt19937 rng(avt::test::Seed() + 8);  // 9 at the default seed
  size_t worst = 0, unexplained = 0;
  int alarms = 0;
  const auto t0 = std::chrono::steady_clock::now();
  // 60 s at 5 Hz (every sixth of the camera's 30 Hz frames, each with its own noise: the full rate
  // would take the test suite two minutes here)
  for (int frame = 0; frame < 300; ++frame) {
    const vision::Intrusion i = cell.Frame(-2.0, rng);
    alarms += i.detected;
    worst = std::max(worst, i.largest_cluster);
    unexplained = std::max(unexplained, i.unexplained);
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE("300 frames (" << s << " s): " << alarms << " alarms; largest unexplained cluster " << worst
                         << " points (threshold 40), at most " << unexplained << " unexplained points in a frame");
  CHECK(alarms == 0);
}

TEST_CASE("the operator's full cloud: every valid pixel, coloured by the distance of the check's voxel it falls in") {
  Cell cell;
  std::mt19937 rng(avt::test::Seed() + 9);
  vision::CellVision vision(vision::CellVisionParams{}, cell.s.door, test::DoorNominal());
  for (const auto& [mesh, X_B] : cell.others) vision.AddModelled(mesh, X_B);
  std::vector<float> depth;
  cell.Render(0.3, rng, &depth);  // the arm 30 cm into the workspace
  const std::vector<vision::DepthView> views{{depth.data(), cell.k2, cell.X_BC}};
  REQUIRE(vision.CheckIntrusion(views).detected);
  std::vector<std::array<float, 4>> full, half;
  vision.FullCloud(views, 1, &full);
  vision.FullCloud(views, 2, &half);
  // every valid pixel once (the check took every 2nd row and column, then 1 cm voxels)
  std::vector<Eigen::Vector3d> pixels, even;
  vision::BackProject(depth, cell.k2, cell.X_BC, 1, &pixels);
  vision::BackProject(depth, cell.k2, cell.X_BC, 2, &even);
  REQUIRE(full.size() == pixels.size());
  CHECK(half.size() == even.size());
  CHECK(full.size() > 4 * vision.cloud().size());  // 4.6 here
  size_t near = 0, far = 0;
  for (size_t i = 0; i < full.size(); ++i) {
    CHECK(std::abs(full[i][0] - pixels[i].x()) < 1e-5);  // the pixel's own point, in B
    const double truth = cell.Truth(pixels[i].cast<double>());
    // the voxel's distance is its mean's: within about half a voxel's diagonal of the point's own
    // (not at the model's edges, where a voxel holds points of two surfaces)
    if (std::abs(full[i][3] - truth) <= 0.009) ++near;
    if (full[i][3] > 0.05) ++far;  // the arm: beyond the colormap's top
  }
  MESSAGE(full.size() << " pixels, " << vision.cloud().size() << " voxels in the check; " << near
                      << " within 9 mm of their own distance to the model, " << far << " beyond 5 cm (the arm)");
  CHECK(near >= full.size() * 97 / 100);  // 98.1 % here
  CHECK(far > 500);
}
