#include "avt/app/treatment_finish.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include <Eigen/Eigenvalues>
#include <toml++/toml.h>

#include "avt/base/error.h"
#include "avt/geometry/mesh_distance.h"

namespace avt::app {

namespace {
constexpr double kMaxSegment = 0.30;  // m
constexpr double kInside = 0.002;     // m below the surface: the controller keeps the tool eps_d above
}  // namespace

FinishPlan PlanFinish(const treatment::TreatmentMap& map, const geometry::Mesh& mesh, const Eigen::Isometry3d& X_BW,
                      double force_n, double max_speed, double spacing_factor) {
  if (!map.has_area()) {
    throw ConfigError("treatment", "treatment.area", "finishing needs an area to treat (a polygon, or \"automatic\")");
  }
  // the area's plane: the area-weighted principal axes of its elements' centroids (W)
  double total = 0.0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (size_t e = 0; e < map.size(); ++e) {
    if (!map.in_area(e)) continue;
    total += map.area(e);
    mean += map.area(e) * map.centroid(e).cast<double>();
  }
  if (!(total > 0.0)) throw ConfigError("treatment", "treatment.area", "the area to treat holds no element of the workpiece");
  mean /= total;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (size_t e = 0; e < map.size(); ++e) {
    if (!map.in_area(e)) continue;
    const Eigen::Vector3d d = map.centroid(e).cast<double>() - mean;
    cov += map.area(e) * d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d u = eig.eigenvectors().col(2), v = eig.eigenvectors().col(1);  // longest, then across

  FinishPlan plan;
  const auto& p = map.params();
  const double r = 0.5 * p.pad_diameter;
  // the force the run pressed with once settled, where the map has treatment (else the caller's):
  // the 90th percentile of the elements' own means (force x time over dwell), so that the slow
  // settling at the start of a stroke (the force rising over ~5 s) does not pull it down
  std::vector<double> means;
  for (size_t e = 0; e < map.size(); ++e) {
    if (map.dwell(e) > 0.05f) means.push_back(map.force_time(e) / map.dwell(e));
  }
  if (means.size() > 20) {
    const size_t k = means.size() * 9 / 10;
    std::nth_element(means.begin(), means.begin() + static_cast<std::ptrdiff_t>(k), means.end());
    force_n = means[k];
  }
  plan.force_n = force_n;
  // rows as far apart as the speed limit allows, from 0.6 to 1 pad radius: the overlapping chords'
  // sum across the rows varies by -5/+6 % at 0.6 r, -36/+10 % at 1 r (computed), and the closer
  // rows need the faster speed
  const double disc = M_PI * r * r;
  if (spacing_factor <= 0.0) {
    const double per_speed = p.band_quantity == treatment::Quantity::kDwell ? disc / p.target : force_n * disc / p.target;
    plan.spacing = std::clamp(per_speed / max_speed, 0.6 * r, r);
  } else {
    plan.spacing = spacing_factor * r;
  }
  double vmin = 1e9, vmax = -1e9;
  for (size_t e = 0; e < map.size(); ++e) {
    if (!map.in_area(e)) continue;
    const double y = (map.centroid(e).cast<double>() - mean).dot(v);
    vmin = std::min(vmin, y);
    vmax = std::max(vmax, y);
  }
  // each row: the span of its under-treated elements along u
  const int rows = std::max(1, static_cast<int>(std::ceil((vmax - vmin) / plan.spacing)));
  std::vector<std::pair<double, double>> span(static_cast<size_t>(rows), {1e9, -1e9});
  for (size_t e = 0; e < map.size(); ++e) {
    if (!map.in_area(e) || map.BandOf(e) >= 0) continue;
    plan.under_m2 += map.area(e);
    const Eigen::Vector3d d = map.centroid(e).cast<double>() - mean;
    const int k = std::clamp(static_cast<int>((d.dot(v) - vmin) / plan.spacing), 0, rows - 1);
    auto& s = span[static_cast<size_t>(k)];
    s.first = std::min(s.first, d.dot(u));
    s.second = std::max(s.second, d.dot(u));
  }
  if (!(plan.under_m2 > 0.0)) throw ConfigError("treatment", "treatment.area", "nothing in the area to treat is under-treated");

  // the rows' points on the surface, 1 mm inside it (the controller keeps the tool eps_d above)
  geometry::MeshDistance surface(mesh);
  auto on_surface = [&](double x, double y) {
    const geometry::ClosestPoint c = surface.Query(mean + x * u + y * v);
    return Eigen::Vector3d(X_BW * (c.point - kInside * c.normal));
  };
  bool forward = true;
  for (int k = 0; k < rows; ++k) {
    const auto& s = span[static_cast<size_t>(k)];
    if (s.first > s.second) continue;
    ++plan.rows;
    const double y = vmin + (k + 0.5) * plan.spacing;
    const double a = forward ? s.first : s.second, b = forward ? s.second : s.first;
    // one straight segment a row: rows run along the area's long direction, which on the door is
    // along the style line; the sag of 20 cm of the door's 4 m radius is 1.25 mm, less than the
    // 2 mm the points lie inside the surface (every stop on the way would over-treat: the
    // automatic mode's segments are rest to rest)
    const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(b - a) / kMaxSegment)));
    for (int i = 0; i <= pieces; ++i) plan.path_B.push_back(on_surface(a + (b - a) * i / pieces, y));
    forward = !forward;
  }
  for (size_t i = 1; i < plan.path_B.size(); ++i) plan.length_m += (plan.path_B[i] - plan.path_B[i - 1]).norm();
  // the speed: rows `spacing` apart each press a disc of area pi r^2 past a point at `speed`, so an
  // element gets F pi r^2 / (spacing speed) on average (force x time); dwell: pi r^2 / (spacing speed)
  double speed = 0.02;
  if (p.band_quantity == treatment::Quantity::kForceTime) speed = force_n * disc / (p.target * plan.spacing);
  if (p.band_quantity == treatment::Quantity::kDwell) speed = disc / (p.target * plan.spacing);
  plan.speed = std::clamp(speed, 0.005, max_speed);
  // rest to rest on every segment at 0.1 m/s^2, the transfer onto the first point, a margin
  const double accel = 0.1;
  plan.duration_s = 15.0;
  for (size_t i = 1; i < plan.path_B.size(); ++i) {
    plan.duration_s += (plan.path_B[i] - plan.path_B[i - 1]).norm() / plan.speed + plan.speed / accel;
  }
  return plan;
}

config::CellConfig WithFinishPath(const config::CellConfig& cell, const FinishPlan& plan) {
  config::CellConfig out = cell;
  for (auto& plugin : out.plugins) {
    if (!plugin.params.table || !plugin.params.table->contains("automatic_path")) continue;
    auto table = std::make_shared<toml::table>(*plugin.params.table);
    toml::array path;
    for (const auto& q : plan.path_B) {
      path.push_back(q.x());
      path.push_back(q.y());
      path.push_back(q.z());
    }
    table->insert_or_assign("automatic_path", std::move(path));
    table->insert_or_assign("automatic_speed", plan.speed);
    table->insert_or_assign("automatic_dwell", 0.0);
    plugin.params.table = std::move(table);
    return out;
  }
  throw ConfigError(cell.source.string(), "plugins", "finishing needs a controller with an automatic_path (the automatic mode)");
}

}  // namespace avt::app
