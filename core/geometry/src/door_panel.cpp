#include "avt/geometry/door_panel.h"

#include <cmath>
#include <numbers>
#include <vector>

namespace avt::geometry {

DoorPanel::DoorPanel(const DoorPanelParams& params) : params_(params) {
  const double turn = params_.crease_turn_deg * std::numbers::pi / 180.0;
  // slope below the style line from the base curvature, then the slope that turns it by `turn`
  const double base_slope = -params_.crease_v / params_.radius_v;
  slope_ = std::tan(std::atan(base_slope) + turn) - base_slope;
  width_ = params_.crease_radius * turn;
}

double DoorPanel::CreaseSlope(double v) const {
  const double a = params_.crease_v - 0.5 * width_;
  if (v <= a) return 0.0;
  if (v >= a + width_) return slope_;
  return slope_ * (v - a) / width_;
}

double DoorPanel::CreaseHeight(double v) const {
  const double a = params_.crease_v - 0.5 * width_;
  if (v <= a) return 0.0;
  if (v >= a + width_) return slope_ * (v - params_.crease_v);
  return 0.5 * slope_ * (v - a) * (v - a) / width_;
}

double DoorPanel::Height(double u, double v) const {
  return -u * u / (2.0 * params_.radius_u) - v * v / (2.0 * params_.radius_v) + CreaseHeight(v);
}

Eigen::Vector2d DoorPanel::Gradient(double u, double v) const {
  return {-u / params_.radius_u, -v / params_.radius_v + CreaseSlope(v)};
}

Eigen::Vector3d DoorPanel::Normal(double u, double v) const {
  const Eigen::Vector2d g = Gradient(u, v);
  return Eigen::Vector3d(-g.x(), -g.y(), 1.0).normalized();
}

Mesh DoorPanel::MakeMesh() const {
  const DoorPanelParams& p = params_;
  // grid lines: counted in integer steps so that the same parameters give the same grid
  std::vector<double> us, vs;
  const int nu = static_cast<int>(std::lround(p.length / p.spacing_u));
  for (int i = 0; i <= nu; ++i) us.push_back(-0.5 * p.length + p.length * i / nu);
  const double v0 = -0.5 * p.height, v3 = 0.5 * p.height;
  const double v1 = p.crease_v - p.crease_band, v2 = p.crease_v + p.crease_band;
  auto add_span = [&](double from, double to, double step, bool last) {
    const int n = std::max(1, static_cast<int>(std::lround((to - from) / step)));
    for (int i = 0; i < n + (last ? 1 : 0); ++i) vs.push_back(from + (to - from) * i / n);
  };
  add_span(v0, v1, p.spacing_v, false);
  add_span(v1, v2, p.spacing_crease, false);
  add_span(v2, v3, p.spacing_v, true);

  Mesh m;
  m.positions.reserve(us.size() * vs.size());
  m.normals.reserve(us.size() * vs.size());
  for (double v : vs) {
    for (double u : us) {
      m.positions.emplace_back(static_cast<float>(u), static_cast<float>(v),
                               static_cast<float>(Height(u, v)));
      m.normals.push_back(Normal(u, v).cast<float>());
    }
  }
  const auto cols = static_cast<uint32_t>(us.size());
  for (uint32_t r = 0; r + 1 < vs.size(); ++r) {
    for (uint32_t c = 0; c + 1 < cols; ++c) {
      const uint32_t i = r * cols + c;
      m.triangles.push_back({i, i + 1, i + cols + 1});
      m.triangles.push_back({i, i + cols + 1, i + cols});
    }
  }
  return m;
}

Mesh MakeTable(double length, double width, double height) {
  const double top = 0.04, leg = 0.06, inset = 0.05;
  Mesh m;
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(0, 0, -0.5 * top);
  m.Append(MakeBox({length, width, top}, X));
  const double leg_height = height - top;
  for (int sx : {-1, 1}) {
    for (int sy : {-1, 1}) {
      X.translation() = Eigen::Vector3d(sx * (0.5 * length - inset - 0.5 * leg),
                                        sy * (0.5 * width - inset - 0.5 * leg),
                                        -top - 0.5 * leg_height);
      m.Append(MakeBox({leg, leg, leg_height}, X));
    }
  }
  return m;
}

}  // namespace avt::geometry
