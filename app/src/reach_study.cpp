#include "avt/app/reach_study.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <tuple>

#include "avt/base/error.h"
#include "placement.h"
#include "avt/geometry/mesh.h"
#include "avt/kinematics/chain.h"
#include "avt/kinematics/ik.h"
#include "avt/kinematics/rpy.h"

namespace avt::app {

namespace {

using kinematics::JointVector;

struct SurfaceSample {
  Eigen::Vector3d p_B;
  Eigen::Vector3d n_B;  // outward normal
};

// One sample per occupied voxel: the triangle centroid nearest the voxel centre.
std::vector<SurfaceSample> SampleSurface(const geometry::Mesh& mesh, const Eigen::Isometry3d& X_BW,
                                         double step) {
  std::map<std::tuple<long, long, long>, std::pair<double, SurfaceSample>> best;
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.positions[t[0]].cast<double>();
    const Eigen::Vector3d b = mesh.positions[t[1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions[t[2]].cast<double>();
    const Eigen::Vector3d normal = (b - a).cross(c - a);
    if (normal.norm() < 1e-12) continue;
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    const Eigen::Vector3d p_B = X_BW * centroid;
    const auto key = std::make_tuple(std::lround(std::floor(p_B.x() / step)),
                                     std::lround(std::floor(p_B.y() / step)),
                                     std::lround(std::floor(p_B.z() / step)));
    const Eigen::Vector3d centre((std::get<0>(key) + 0.5) * step, (std::get<1>(key) + 0.5) * step,
                                 (std::get<2>(key) + 0.5) * step);
    const double distance = (p_B - centre).norm();
    auto it = best.find(key);
    if (it == best.end() || distance < it->second.first) {
      best[key] = {distance, SurfaceSample{p_B, X_BW.linear() * normal.normalized()}};
    }
  }
  std::vector<SurfaceSample> samples;
  for (const auto& [key, entry] : best) samples.push_back(entry.second);
  return samples;
}

std::string JsonEscape(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out;
}

double LimitMarginDeg(const kinematics::Chain& chain, const JointVector& q) {
  double margin = std::numeric_limits<double>::infinity();
  for (int i = 0; i < chain.num_joints(); ++i) {
    margin = std::min({margin, q[i] - chain.joint(i).lower, chain.joint(i).upper - q[i]});
  }
  return margin * 180.0 / std::numbers::pi;
}

}  // namespace

ReachStudySummary RunReachStudy(const config::CellConfig& cell, const ReachStudyOptions& options,
                                const std::filesystem::path& out_dir) {
  const auto chain = kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link,
                                                      cell.robot.tip_link, cell.robot.joints);
  const geometry::Mesh mesh = geometry::LoadMesh(cell.workpiece.mesh);
  const Eigen::Isometry3d X_BW = ToIsometry(cell.workpiece.X_BO);
  const auto samples = SampleSurface(mesh, X_BW, options.grid_step);

  // Seeds: the cell's home (or mid-range), the solution above the workpiece's centre, then a
  // fixed spread over the joint ranges. The same seeds for every sample, so results do not depend
  // on the order of the samples.
  const int n = chain.num_joints();
  JointVector home(n);
  if (!cell.robot.home.empty()) {
    if (static_cast<int>(cell.robot.home.size()) != n) {
      throw ConfigError(cell.source.string(), "robot.home",
                        "has " + std::to_string(cell.robot.home.size()) + " values for a chain of " +
                            std::to_string(n) + " joints");
    }
    for (int i = 0; i < n; ++i) home[i] = cell.robot.home[static_cast<size_t>(i)];
    if (!chain.WithinPositionLimits(home)) {
      throw ConfigError(cell.source.string(), "robot.home", "is outside the joint limits");
    }
  } else {
    for (int i = 0; i < n; ++i) {
      const auto& j = chain.joint(i);
      home[i] = std::isfinite(j.lower) ? 0.5 * (j.lower + j.upper) : 0.0;
    }
  }
  std::vector<JointVector> seeds = {home};
  kinematics::ToolPlacement centre;
  centre.position_B = X_BW.translation() + 0.10 * (X_BW.linear() * Eigen::Vector3d::UnitZ());
  centre.approach_B = -(X_BW.linear() * Eigen::Vector3d::UnitZ());
  const auto spread = kinematics::SpreadSeeds(chain, 16);
  const auto centre_solution = kinematics::SolveToolPlacementFromSeeds(
      chain, std::vector<JointVector>{home}, centre);
  if (centre_solution.converged) seeds.push_back(centre_solution.q);
  seeds.insert(seeds.end(), spread.begin(), spread.end());

  std::filesystem::create_directories(out_dir);
  ReachStudySummary summary;
  summary.csv = out_dir / "reach.csv";
  summary.json = out_dir / "summary.json";
  std::ofstream csv(summary.csv);
  if (!csv) throw ConfigError(summary.csv.string(), "", "cannot write the output file");
  csv << "x,y,z,nx,ny,nz,reachable,position_error_mm,angle_error_deg,limit_margin_deg,manipulability";
  for (int i = 0; i < n; ++i) csv << ",q" << (i + 1);
  csv << "\n";

  summary.min_manipulability = std::numeric_limits<double>::infinity();
  summary.min_limit_margin_deg = std::numeric_limits<double>::infinity();
  char line[256];
  for (const auto& s : samples) {
    kinematics::ToolPlacement target;
    target.position_B = s.p_B + options.standoff * s.n_B;
    target.approach_B = -s.n_B;
    const auto r = kinematics::SolveToolPlacementFromSeeds(chain, seeds, target);
    Eigen::Isometry3d X_BT;
    kinematics::Jacobian J;
    chain.GeometricJacobian(r.q, &X_BT, &J);
    const double manipulability = std::sqrt(std::max(0.0, (J * J.transpose()).determinant()));
    const double margin = LimitMarginDeg(chain, r.q);
    ++summary.samples;
    if (r.converged) {
      ++summary.reachable;
      summary.min_manipulability = std::min(summary.min_manipulability, manipulability);
      summary.min_limit_margin_deg = std::min(summary.min_limit_margin_deg, margin);
      summary.max_position_error_mm = std::max(summary.max_position_error_mm, r.position_error * 1e3);
    }
    std::snprintf(line, sizeof line, "%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%d,%.4f,%.4f,%.2f,%.6f",
                  s.p_B.x(), s.p_B.y(), s.p_B.z(), s.n_B.x(), s.n_B.y(), s.n_B.z(),
                  r.converged ? 1 : 0, r.position_error * 1e3, r.angle_error * 180.0 / std::numbers::pi,
                  margin, manipulability);
    csv << line;
    for (int i = 0; i < n; ++i) {
      std::snprintf(line, sizeof line, ",%.6f", r.q[i]);
      csv << line;
    }
    csv << "\n";
  }
  if (summary.reachable == 0) {
    summary.min_manipulability = 0.0;
    summary.min_limit_margin_deg = 0.0;
  }

  std::ofstream json(summary.json);
  if (!json) throw ConfigError(summary.json.string(), "", "cannot write the output file");
  std::snprintf(line, sizeof line,
                "{\n  \"cell\": \"%s\",\n  \"samples\": %d,\n  \"reachable\": %d,\n"
                "  \"reachable_fraction\": %.4f,\n  \"min_manipulability\": %.6f,\n"
                "  \"min_limit_margin_deg\": %.3f,\n  \"max_position_error_mm\": %.5f\n}\n",
                JsonEscape(cell.name).c_str(), summary.samples, summary.reachable,
                summary.samples ? static_cast<double>(summary.reachable) / summary.samples : 0.0,
                summary.min_manipulability, summary.min_limit_margin_deg,
                summary.max_position_error_mm);
  json << line;
  return summary;
}

}  // namespace avt::app
