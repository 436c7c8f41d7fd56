#include "avt/app/scene.h"

#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>

#include "avt/base/error.h"
#include "avt/geometry/mesh.h"
#include "avt/safety/supervisor.h"
#include "placement.h"

namespace avt::app {

void SetCloudDrawing(render::Renderer* renderer, const std::string& path, int stride) {
  if (path == "points") {
    renderer->set_cloud_path(render::CloudPath::kPoints);
  } else if (path == "splat") {
    renderer->set_cloud_path(render::CloudPath::kSplat);
  } else if (!path.empty()) {
    throw std::invalid_argument("the cloud's path is points or splat, not '" + path + "'");
  }
  if (stride > 0) renderer->set_cloud_stride(stride);
}

namespace {

render::Rgba ToRgba(const safety::Rgb& c) { return render::FromBytes(c.r, c.g, c.b); }

// Area-uniform samples of a mesh's triangles placed by X.
void Sample(const geometry::Mesh& mesh, const Eigen::Isometry3d& X, size_t n, std::mt19937& rng,
            std::vector<Eigen::Vector3d>* out) {
  std::vector<double> cumulative;
  cumulative.reserve(mesh.triangles.size());
  double total = 0.0;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3f a = mesh.positions[t[0]], b = mesh.positions[t[1]], c = mesh.positions[t[2]];
    total += 0.5 * static_cast<double>((b - a).cross(c - a).norm());
    cumulative.push_back(total);
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (size_t i = 0; i < n; ++i) {
    const double pick = u(rng) * total;
    const size_t k = static_cast<size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    const auto& t = mesh.triangles[std::min(k, mesh.triangles.size() - 1)];
    double r1 = u(rng), r2 = u(rng);
    if (r1 + r2 > 1.0) {
      r1 = 1.0 - r1;
      r2 = 1.0 - r2;
    }
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>(), b = mesh.positions[t[1]].cast<double>(),
                          c = mesh.positions[t[2]].cast<double>();
    out->push_back(X * (a + r1 * (b - a) + r2 * (c - a)));
  }
}

}  // namespace

AvScene::AvScene(const config::CellConfig& cell, render::Renderer* renderer)
    : renderer_(renderer),
      chain_(kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.robot.tip_link,
                                             cell.robot.joints)) {
  visuals_ = kinematics::LoadVisuals(cell.robot.urdf, chain_, kinematics::PackagePaths::WithEnvironment(cell.robot.packages));
  for (const auto& v : visuals_) {
    geometry::Mesh mesh = geometry::LoadMesh(v.mesh);
    for (auto& p : mesh.positions) p = p.cwiseProduct(v.scale.cast<float>());
    visual_meshes_.push_back(renderer_->AddMesh(mesh));
  }
  workpiece_ = geometry::LoadMesh(cell.workpiece.mesh);
  workpiece_mesh_ = renderer_->AddMesh(workpiece_);
  X_BW_ = ToIsometry(cell.workpiece.X_BO);
  if (cell.table) {
    table_ = geometry::LoadMesh(cell.table->mesh);
    table_mesh_ = renderer_->AddMesh(table_);
    X_BT_table_ = ToIsometry(cell.table->X_BO);
    has_table_ = true;
  }
  model_ = std::make_unique<geometry::MeshDistance>(workpiece_);
  model_->SetPose(X_BW_);
}

void AvScene::SetWorkpiecePose(const Eigen::Isometry3d& X_BW) {
  X_BW_ = X_BW;
  model_->SetPose(X_BW_);
}

Eigen::Vector3d AvScene::WorkpieceCentre() const {
  const Eigen::AlignedBox3f box = workpiece_.Bounds();
  return X_BW_ * box.center().cast<double>();
}

void AvScene::SetScript(const config::OperatorScript& script, const Eigen::Vector3d& stylus_start) {
  goals_.clear();
  paths_.clear();
  const Eigen::Vector3d up =
      Eigen::Vector3d(script.approach_axis[0], script.approach_axis[1], script.approach_axis[2]).normalized();
  auto on_surface = [&](const Eigen::Vector3d& p) {
    const geometry::ClosestPoint c = model_->Query(p);
    return Eigen::Vector3d(c.point + 0.001 * c.normal);  // 1 mm above, so that it is not hidden in it
  };
  Eigen::Vector3d at = stylus_start;
  for (const auto& step : script.steps) {
    using A = config::OperatorStep::Action;
    if (step.action == A::kMove) at = Eigen::Vector3d(step.to[0], step.to[1], step.to[2]);
    if (step.action == A::kPress && step.depth > 0.0) {
      goals_.push_back(on_surface(at));
      at -= step.depth * up;
    } else if (step.action == A::kPress) {
      at -= step.depth * up;
    }
    if (step.action == A::kPath) {
      std::vector<Eigen::Vector3d> path;
      Eigen::Vector3d from = at;
      for (const auto& p : step.points) {
        const Eigen::Vector3d to(p[0], p[1], p[2]);
        for (int k = 0; k <= 40; ++k) path.push_back(on_surface(from + (to - from) * (k / 40.0)));
        from = to;
      }
      at = from;
      paths_.push_back(std::move(path));
    }
  }
}

void AvScene::SimulateCloud(const Eigen::Isometry3d& X_BW_actual, const Eigen::Isometry3d& X_BW_model, size_t points,
                            uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Eigen::Vector3d> p;
  p.reserve(points);
  const size_t on_table = has_table_ ? points / 3 : 0;
  Sample(workpiece_, X_BW_actual, points - on_table, rng, &p);
  if (has_table_) Sample(table_, X_BT_table_, on_table, rng, &p);
  std::normal_distribution<double> noise(0.0, 0.001);
  geometry::MeshDistance model(workpiece_);
  model.SetPose(X_BW_model);
  std::unique_ptr<geometry::MeshDistance> table;
  if (has_table_) {
    table = std::make_unique<geometry::MeshDistance>(table_);
    table->SetPose(X_BT_table_);
  }
  std::vector<render::CloudPoint> cloud;
  cloud.reserve(p.size());
  int32_t hint = -1;
  for (auto& x : p) {
    x += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const geometry::ClosestPoint c = model.Query(x, hint);
    hint = c.triangle;
    double d = c.distance;
    if (table) d = std::min(d, table->Query(x).distance);
    cloud.push_back({static_cast<float>(x.x()), static_cast<float>(x.y()), static_cast<float>(x.z()),
                     static_cast<float>(d)});
  }
  renderer_->SetCloud(cloud);
}

void AvScene::SetTreatment(const treatment::TreatmentMap& map, const TreatmentShading& shading) {
  if (treatment_mesh_ < 0) {
    std::vector<Eigen::Vector3f> normals(map.size());
    for (size_t e = 0; e < map.size(); ++e) normals[e] = map.normal(e);
    treatment_mesh_ = renderer_->AddColoredMesh(map.corners(), normals);
  }
  const double range = shading.range > 0.0 ? shading.range : DefaultRange(map, shading.quantity);
  treatment_rgb_.resize(map.size());
  treatment_drawn_.resize(map.size());
  for (size_t e = 0; e < map.size(); ++e) treatment_drawn_[e] = ElementColor(map, e, shading, range, &treatment_rgb_[e]) ? 1 : 0;
  renderer_->SetColoredMesh(treatment_mesh_, treatment_rgb_, treatment_drawn_);
  render::MapLegend& l = treatment_legend_;
  l.show = true;
  l.title = "treatment: " + ShadingLabel(map, shading);
  l.band = shading.band;
  l.top = static_cast<float>(range);
  l.unit = treatment::QuantityUnit(shading.quantity);
  const auto& p = map.params();
  char text[160];
  std::snprintf(text, sizeof text, "under %.2f", p.target * (1.0 - p.band));
  l.band_labels[0] = text;
  std::snprintf(text, sizeof text, "within +-%.0f%%", 100.0 * p.band);
  l.band_labels[1] = text;
  std::snprintf(text, sizeof text, "over %.2f", p.target * (1.0 + p.band));
  l.band_labels[2] = text;
  treatment_coverage_ = map.ComputeCoverage();
  const treatment::Coverage& c = treatment_coverage_;
  std::snprintf(text, sizeof text, "%s: treated %.0f%%  within %.0f%%  under %.0f%%  over %.0f%%",
                map.has_area() ? "area" : "workpiece", 100.0 * c.treated, 100.0 * c.within, 100.0 * c.under, 100.0 * c.over);
  l.footer = text;
}

render::Frame AvScene::MakeFrame(const CellFrameState& s) const {
  render::Frame f;
  kinematics::JointVector q(chain_.num_joints());
  for (int i = 0; i < q.size(); ++i) q[i] = i < s.joints ? s.q[static_cast<size_t>(i)] : 0.0;
  std::vector<Eigen::Isometry3d> X_BV;
  kinematics::VisualPoses(chain_, visuals_, q, &X_BV);
  for (size_t i = 0; i < visuals_.size(); ++i) {
    const auto& c = visuals_[i].rgba;
    f.meshes.push_back({visual_meshes_[i], X_BV[i], {c[0], c[1], c[2], c[3]}, false});
  }
  f.meshes.push_back({workpiece_mesh_, X_BW_, render::FromBytes(175, 185, 200), false});
  if (has_table_) f.meshes.push_back({table_mesh_, X_BT_table_, render::FromBytes(120, 105, 90), false});
  if (treatment_mesh_ >= 0 && treatment_visible_) {  // on the workpiece, wherever vision has it
    f.colored.push_back({treatment_mesh_, X_BW_});
    f.map_legend = treatment_legend_;
  }
  // the state indicator: a ball around the polisher's body, 11 cm behind the TCP along the tool
  // axis, wider than the tool so that it shows from every side
  const Eigen::Isometry3d X_BT = chain_.ForwardKinematics(q);
  render::Marker indicator;
  indicator.position = X_BT * Eigen::Vector3d(0.0, 0.0, -0.11);
  indicator.radius = 0.05;
  indicator.color = ToRgba(safety::StateColor(static_cast<safety::State>(s.indicator)));
  f.markers.push_back(indicator);
  if (s.has_stylus) {
    render::Marker stylus;
    stylus.position = s.stylus;
    stylus.radius = 0.012;
    stylus.color = render::FromBytes(235, 235, 235);
    stylus.unlit = false;
    f.markers.push_back(stylus);
  }
  for (const auto& g : goals_) f.markers.push_back({g, 0.008, render::FromBytes(255, 0, 200), true});
  f.paths = paths_;
  return f;
}

}  // namespace avt::app
