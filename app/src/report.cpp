#include "avt/base/input_file.h"
#include "avt/app/report.h"

#include "avt/app/treatment_view.h"
#include "avt/render/image.h"
#include "avt/treatment/treatment_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <vector>

#include "avt/base/error.h"
#include "avt/control/task_priority_controller.h"
#include "avt/kinematics/rpy.h"
#include "avt/plot/plot.h"

namespace avt::app {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

struct Log {
  std::map<std::string, std::vector<double>> columns;
  std::vector<std::string> state;
  std::vector<std::string> indicator;  // the supervisor's state (logs since the haptics issue)
  size_t rows = 0;
  const std::vector<double>& operator[](const std::string& name) const { return columns.at(name); }
};

Log ReadLog(const std::filesystem::path& file) {
  CheckInputFile(file, kLogInput);
  std::ifstream in(file);
  if (!in) throw ConfigError(file.string(), "", "cannot open the log");
  std::string line;
  if (!std::getline(in, line)) throw ConfigError(file.string(), "", "the log is empty");
  std::vector<std::string> names;
  std::stringstream header(line);
  for (std::string name; std::getline(header, name, ',');) names.push_back(name);
  for (const char* required : {"t", "x", "y", "z", "roll", "pitch", "yaw", "x_ref", "y_ref", "z_ref", "d", "nx", "ny",
                               "nz", "phi_d", "approach_active", "force_normal", "qdd_level1", "state"}) {
    if (std::find(names.begin(), names.end(), required) == names.end()) {
      throw ConfigError(file.string(), required, "column missing: not a log of `avteleop run`", 1);
    }
  }
  Log log;
  int number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line[0] == '#') continue;  // a comment: why a run ended early
    std::vector<std::string> cells;
    std::stringstream row(line);
    for (std::string cell; std::getline(row, cell, ',');) cells.push_back(cell);
    if (!line.empty() && line.back() == ',') cells.emplace_back();  // an empty last cell
    if (cells.size() != names.size()) {
      throw ConfigError(file.string(), "", "row has " + std::to_string(cells.size()) + " cells, the header " +
                                               std::to_string(names.size()), number);
    }
    for (size_t i = 0; i < names.size(); ++i) {
      if (names[i] == "state") {
        log.state.push_back(cells[i]);
        continue;
      }
      if (names[i] == "indicator") {
        log.indicator.push_back(cells[i]);
        continue;
      }
      double value = std::numeric_limits<double>::quiet_NaN();
      if (!cells[i].empty()) {
        char* end = nullptr;
        value = std::strtod(cells[i].c_str(), &end);
        if (end == cells[i].c_str()) throw ConfigError(file.string(), names[i], "not a number: " + cells[i], number);
      }
      log.columns[names[i]].push_back(value);
    }
    ++log.rows;
  }
  if (log.rows < 2) throw ConfigError(file.string(), "", "the log has fewer than two rows");
  return log;
}

std::optional<double> Rms(const std::vector<double>& v) {
  if (v.empty()) return std::nullopt;
  double s = 0;
  for (double x : v) s += x * x;
  return std::sqrt(s / v.size());
}

std::string Json(const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return "null";
  char text[32];
  std::snprintf(text, sizeof text, "%.4f", *v);
  return text;
}

std::string Md(const std::optional<double>& v, const char* unit) {
  if (!v || !std::isfinite(*v)) return "—";
  char text[48];
  std::snprintf(text, sizeof text, "%.2f %s", *v, unit);
  return text;
}

}  // namespace

ReportSummary WriteReport(const std::filesystem::path& log_file, const std::filesystem::path& out_dir,
                          const ReportOptions& options) {
  const Log log = ReadLog(log_file);
  std::filesystem::create_directories(out_dir);
  const auto& t = log["t"];
  const double Ts = (t.back() - t.front()) / static_cast<double>(log.rows - 1);
  ReportSummary s;
  s.duration_s = t.back() - t.front() + Ts;

  // the columns every measure below reads, gathered once
  const auto& d = log["d"];
  const auto& force_normal = log["force_normal"];
  std::vector<Eigen::Vector3d> tool(log.rows), ref(log.rows), normal(log.rows), rpy(log.rows);
  std::vector<bool> driven(log.rows);
  for (size_t k = 0; k < log.rows; ++k) {
    tool[k] = {log["x"][k], log["y"][k], log["z"][k]};
    ref[k] = {log["x_ref"][k], log["y_ref"][k], log["z_ref"][k]};
    normal[k] = {log["nx"][k], log["ny"][k], log["nz"][k]};
    rpy[k] = {log["roll"][k], log["pitch"][k], log["yaw"][k]};
    driven[k] = log.state[k] == "engaged" || log.state[k] == "automatic";
  }

  // per row: the orientation error, the tracking error, the force, while someone drives
  std::vector<double> orientation_errors, xy_errors, forces, roll_ref(log.rows), pitch_ref(log.rows);
  s.min_distance_mm = 1e9;
  for (size_t k = 0; k < log.rows; ++k) {
    s.min_distance_mm = std::min(s.min_distance_mm, d[k] * 1e3);
    if (log["approach_active"][k] > 0.5) s.constraint_active_s += Ts;
    const Eigen::Vector2d o_ref = control::TaskPriorityController::OrientationOfVector(normal[k], rpy[k].z());
    roll_ref[k] = o_ref.x();
    pitch_ref[k] = o_ref.y();
    if (!driven[k]) continue;
    // orientation matters near the surface: far above it n swings as the nearest point moves
    const Eigen::Vector3d z = kinematics::RotationFromRpy(rpy[k]).col(2);
    if (d[k] < 0.02) orientation_errors.push_back(std::acos(std::clamp(z.dot(normal[k]), -1.0, 1.0)) * kDeg);
    xy_errors.push_back((tool[k] - ref[k]).head<2>().norm() * 1e3);
    if (std::isfinite(force_normal[k]) && force_normal[k] > 0.5) forces.push_back(force_normal[k]);
  }
  s.orientation_rms_deg = Rms(orientation_errors);
  if (!orientation_errors.empty()) s.orientation_max_deg = *std::max_element(orientation_errors.begin(), orientation_errors.end());
  s.xy_tracking_rms_mm = Rms(xy_errors);

  // path deviation: while the tool is down on the surface and the reference moves along it, the
  // tool's distance from the reference's own path, across it (the component along n removed)
  std::vector<double> deviations;
  const size_t window = static_cast<size_t>(3.0 / Ts);
  for (size_t k = 1; k < log.rows; ++k) {
    if (!driven[k] || d[k] > options.eps_d + 0.002 || (ref[k] - ref[k - 1]).norm() / Ts < 0.001) continue;
    const Eigen::Vector3d& n = normal[k];
    double best = 1e9;
    for (size_t j = k > window ? k - window : 1; j < std::min(log.rows, k + window); ++j) {
      const Eigen::Vector3d ab = ref[j] - ref[j - 1];
      const double u =
          ab.squaredNorm() > 0 ? std::clamp((tool[k] - ref[j - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      const Eigen::Vector3d e = tool[k] - (ref[j - 1] + u * ab);
      best = std::min(best, (e - e.dot(n) * n).norm());
    }
    deviations.push_back(best * 1e3);
  }
  if (deviations.size() > 10) {
    double mean = 0, var = 0;
    for (double v : deviations) mean += v / deviations.size();
    for (double v : deviations) var += (v - mean) * (v - mean) / deviations.size();
    s.path_deviation_max_mm = *std::max_element(deviations.begin(), deviations.end());
    s.path_deviation_std_mm = std::sqrt(var);
  }
  std::sort(forces.begin(), forces.end());
  const double force_p5 = forces.empty() ? 0.0 : forces[forces.size() * 5 / 100];
  const double force_p95 = forces.empty() ? 0.0 : forces[forces.size() * 95 / 100];
  if (forces.size() > 10) {
    double mean = 0;
    for (double f : forces) mean += f / forces.size();
    s.contact_force_mean_n = mean;
    s.contact_force_max_n = forces.back();
    s.contact_force_range_n = force_p95 - force_p5;
  }

  // figures; the references only where someone drives (NaN elsewhere: not drawn)
  auto series = [&](const std::string& column, double scale, const char* name, plot::Color color, bool dashed = false) {
    plot::Series out{name, t, log[column], color, dashed, false};
    const bool reference = column.find("_ref") != std::string::npos;
    for (size_t k = 0; k < out.y.size(); ++k) {
      out.y[k] = reference && !driven[k] ? std::numeric_limits<double>::quiet_NaN() : out.y[k] * scale;
    }
    return out;
  };
  plot::WritePng({"Approach (Fig. 9): distance to the door and the Level 2 constraint", "t (s)",
                  {{"d (mm)", {series("d", 1e3, "d", plot::kBlue)}, {{"eps_d", options.eps_d * 1e3, plot::kRed}}},
                   {"active", {series("approach_active", 1.0, "pos(phi_d)", plot::kOrange)}, {}}}},
                 out_dir / "distance.png");
  plot::Series roll_reference{"roll_ref", t, roll_ref, plot::kRed, true, false};
  plot::Series pitch_reference{"pitch_ref", t, pitch_ref, plot::kRed, true, false};
  for (double& v : roll_reference.y) v *= kDeg;
  for (double& v : pitch_reference.y) v *= kDeg;
  // roll is near +-180 deg for a tool pointing down: unwrap it by continuity, the reference next to it
  plot::Series roll = series("roll", kDeg, "roll", plot::kBlue);
  for (size_t k = 1; k < roll.y.size(); ++k) roll.y[k] = roll.y[k - 1] + std::remainder(roll.y[k] - roll.y[k - 1], 360.0);
  for (size_t k = 0; k < roll.y.size(); ++k) {
    roll_reference.y[k] = roll.y[k] + std::remainder(roll_reference.y[k] - roll.y[k], 360.0);
  }
  for (size_t k = 0; k < log.rows; ++k) {
    if (!driven[k]) roll_reference.y[k] = pitch_reference.y[k] = std::numeric_limits<double>::quiet_NaN();
  }
  plot::WritePng({"Pose and reference (Fig. 10)", "t (s)",
                  {{"x (mm)", {series("x", 1e3, "x", plot::kBlue), series("x_ref", 1e3, "x_ref", plot::kRed, true)}, {}},
                   {"y (mm)", {series("y", 1e3, "y", plot::kBlue), series("y_ref", 1e3, "y_ref", plot::kRed, true)}, {}},
                   {"z (mm)", {series("z", 1e3, "z", plot::kBlue), series("z_ref", 1e3, "z_ref", plot::kRed, true)}, {}},
                   {"roll (deg)", {roll, roll_reference}, {}},
                   {"pitch (deg)", {series("pitch", kDeg, "pitch", plot::kBlue), pitch_reference}, {}}},
                  960, 150},
                 out_dir / "pose.png");
  // a projection of the trajectory (mm), the reference masked where nobody drives
  auto projection = [&](const char* name, const std::string& x, const std::string& y, plot::Color color,
                        bool reference) {
    plot::Series out{name, log[x], log[y], color, reference, false};
    for (size_t k = 0; k < log.rows; ++k) {
      const bool hidden = reference && !driven[k];
      out.x[k] = hidden ? std::numeric_limits<double>::quiet_NaN() : out.x[k] * 1e3;
      out.y[k] = hidden ? std::numeric_limits<double>::quiet_NaN() : out.y[k] * 1e3;
    }
    return out;
  };
  const plot::Series top = projection("tool", "y", "x", plot::kBlue, false);
  const plot::Series ends{"start, end", {top.x.front(), top.x.back()}, {top.y.front(), top.y.back()}, plot::kBlack, false, true};
  // treated points: where the tool was held down on the surface for more than 3 s
  std::vector<size_t> treated;
  for (size_t k = 0, held = 0; k < log.rows; ++k) {
    const bool down = d[k] < options.eps_d + 0.002 && log.state[k].rfind("holding", 0) != 0;
    held = down ? held + 1 : 0;
    if (held == static_cast<size_t>(3.0 / Ts)) treated.push_back(k);
  }
  auto treated_points = [&](int x, int y) {
    plot::Series out{"treated points", {}, {}, plot::kGreen, false, true};
    for (size_t k : treated) {
      out.x.push_back(tool[k][x] * 1e3);
      out.y.push_back(tool[k][y] * 1e3);
    }
    return out;
  };
  plot::WritePng({"Tool trajectory, top view (Fig. 12)", "y (mm), robot base frame",
                  {{"x (mm)", {projection("reference", "y_ref", "x_ref", plot::kRed, true), top, ends, treated_points(1, 0)},
                    {}}},
                  720, 560, true},
                 out_dir / "trajectory.png");
  // the same trajectory from the side: with the top view, the 3-D path
  plot::WritePng({"Tool trajectory, side view (Fig. 12)", "y (mm), robot base frame",
                  {{"z (mm)", {projection("reference", "y_ref", "z_ref", plot::kRed, true),
                               projection("tool", "y", "z", plot::kBlue, false), treated_points(1, 2)},
                    {}}},
                  720, 420, true},
                 out_dir / "trajectory_side.png");
  plot::WritePng({"Commanded joint acceleration after each level (Fig. 13), norm", "t (s)",
                  {{"level 1", {series("qdd_level1", 1.0, "rad/s^2", plot::kBlue)}, {}},
                   {"level 2", {series("qdd_level2", 1.0, "rad/s^2", plot::kOrange)}, {}},
                   {"level 3", {series("qdd_level3", 1.0, "rad/s^2", plot::kGreen)}, {}}},
                  960, 150},
                 out_dir / "accelerations.png");
  // the haptic force of Eq. (10) (Fig. 11), when the log has it
  bool haptic = log.columns.count("haptic_fx") > 0;
  if (haptic) {
    double max = -1.0;
    for (const char* c : {"haptic_fx", "haptic_fy", "haptic_fz"}) {
      for (double v : log[c]) {
        if (std::isfinite(v)) max = std::max(max, std::abs(v));
      }
    }
    haptic = max >= 0.0;
    if (haptic) s.haptic_force_max_n = max;
  }
  if (haptic) {
    const std::vector<plot::Marker> limits = {{"device limit", 1.0, plot::kRed}, {"", -1.0, plot::kRed}};
    plot::WritePng({"Haptic force felt at the stylus (Fig. 11), Eq. (10)", "t (s)",
                    {{"Fx (N)", {series("haptic_fx", 1.0, "", plot::kBlue)}, limits},
                     {"Fy (N)", {series("haptic_fy", 1.0, "", plot::kBlue)}, limits},
                     {"Fz (N)", {series("haptic_fz", 1.0, "", plot::kBlue)}, limits}},
                    960, 150},
                   out_dir / "haptic.png");
  }
  std::vector<plot::Marker> force_markers;
  if (s.contact_force_mean_n) {
    force_markers = {{"mean", *s.contact_force_mean_n, plot::kBlack},
                     {"range (5-95 %)", force_p5, plot::kRed},
                     {"", force_p95, plot::kRed}};
  }
  plot::WritePng({"Contact force (Fig. 20): the tool pressing on the door along n", "t (s)",
                  {{"force (N)", {series("force_normal", 1.0, "force", plot::kBlue)}, force_markers}}, 960, 260},
                 out_dir / "force.png");

  // the treatment map, when the run left one beside its log
  std::filesystem::path map_file = options.treatment_map;
  if (map_file.empty()) {
    std::filesystem::path beside = log_file;
    beside.replace_extension(".treatment");
    if (std::filesystem::exists(beside)) map_file = beside;
  }
  if (!map_file.empty()) {
    const treatment::TreatmentMap map = treatment::TreatmentMap::LoadFile(map_file);
    const auto& p = map.params();
    render::WritePng(RenderTreatmentTopView(map, {p.band_quantity, false, 0.0}), out_dir / "treatment.png");
    render::WritePng(RenderTreatmentTopView(map, {p.band_quantity, true, 0.0}), out_dir / "treatment_band.png");
    const treatment::Coverage c = map.ComputeCoverage();
    s.has_treatment = true;
    s.treatment_has_area = map.has_area();
    s.treatment_area_m2 = c.area_m2;
    s.treatment_treated = c.treated;
    s.treatment_within = c.within;
    s.treatment_under = c.under;
    s.treatment_over = c.over;
    s.treatment_treated_m2 = c.treated_m2;
    s.treatment_treated_within = c.treated_within;
    s.treatment_treated_under = c.treated_under;
    s.treatment_treated_over = c.treated_over;
    s.treatment_target = p.target;
    s.treatment_band = p.band;
    s.treatment_quantity = treatment::QuantityName(p.band_quantity);
    s.treatment_max_force_time = map.MaxValue(treatment::Quantity::kForceTime);
    s.treatment_map = map_file;
  }

  // the numbers
  std::ofstream json(out_dir / "summary.json");
  json << "{\n"
       << "  \"log\": \"" << log_file.filename().string() << "\",\n"
       << "  \"duration_s\": " << Json(s.duration_s) << ",\n"
       << "  \"min_distance_mm\": " << Json(s.min_distance_mm) << ",\n"
       << "  \"constraint_active_s\": " << Json(s.constraint_active_s) << ",\n"
       << "  \"orientation_rms_deg\": " << Json(s.orientation_rms_deg) << ",\n"
       << "  \"orientation_max_deg\": " << Json(s.orientation_max_deg) << ",\n"
       << "  \"xy_tracking_rms_mm\": " << Json(s.xy_tracking_rms_mm) << ",\n"
       << "  \"path_deviation_max_mm\": " << Json(s.path_deviation_max_mm) << ",\n"
       << "  \"path_deviation_std_mm\": " << Json(s.path_deviation_std_mm) << ",\n"
       << "  \"contact_force_mean_n\": " << Json(s.contact_force_mean_n) << ",\n"
       << "  \"contact_force_max_n\": " << Json(s.contact_force_max_n) << ",\n"
       << "  \"contact_force_range_n\": " << Json(s.contact_force_range_n) << ",\n"
       << "  \"haptic_force_max_n\": " << Json(s.haptic_force_max_n) << ",\n";
  if (s.has_treatment) {
    json << "  \"treatment\": {\n"
         << "    \"map\": \"" << s.treatment_map.filename().string() << "\",\n"
         << "    \"area\": \"" << (s.treatment_has_area ? "area to treat" : "whole workpiece") << "\",\n"
         << "    \"area_m2\": " << Json(s.treatment_area_m2) << ",\n"
         << "    \"quantity\": \"" << s.treatment_quantity << "\",\n"
         << "    \"target\": " << Json(s.treatment_target) << ",\n"
         << "    \"band\": " << Json(s.treatment_band) << ",\n"
         << "    \"treated_pct\": " << Json(100.0 * s.treatment_treated) << ",\n"
         << "    \"within_pct\": " << Json(100.0 * s.treatment_within) << ",\n"
         << "    \"under_pct\": " << Json(100.0 * s.treatment_under) << ",\n"
         << "    \"over_pct\": " << Json(100.0 * s.treatment_over) << ",\n"
         << "    \"treated_m2\": " << Json(s.treatment_treated_m2) << ",\n"
         << "    \"treated_within_pct\": " << Json(100.0 * s.treatment_treated_within) << ",\n"
         << "    \"treated_under_pct\": " << Json(100.0 * s.treatment_treated_under) << ",\n"
         << "    \"treated_over_pct\": " << Json(100.0 * s.treatment_treated_over) << ",\n"
         << "    \"max_force_time_ns\": " << Json(s.treatment_max_force_time) << "\n"
         << "  }\n";
  } else {
    json << "  \"treatment\": null\n";
  }
  json << "}\n";
  std::ofstream md(out_dir / "report.md");
  md << "# Run report: " << log_file.filename().string() << "\n\n"
     << "| quantity | value |\n|---|---|\n"
     << "| duration | " << Md(s.duration_s, "s") << " |\n"
     << "| closest approach to the door (d) | " << Md(s.min_distance_mm, "mm") << " |\n"
     << "| Level 2 constraint active | " << Md(s.constraint_active_s, "s") << " |\n"
     << "| tool axis vs n, rms / max (driven, within 20 mm of the door) | " << Md(s.orientation_rms_deg, "deg") << " / "
     << Md(s.orientation_max_deg, "deg") << " |\n"
     << "| x-y tracking error, rms (while driven) | " << Md(s.xy_tracking_rms_mm, "mm") << " |\n"
     << "| path deviation, max / std (in contact, moving) | " << Md(s.path_deviation_max_mm, "mm") << " / "
     << Md(s.path_deviation_std_mm, "mm") << " |\n"
     << "| contact force, mean / max / range (5-95 %) | " << Md(s.contact_force_mean_n, "N") << " / "
     << Md(s.contact_force_max_n, "N") << " / " << Md(s.contact_force_range_n, "N") << " |\n"
     << "| haptic force, max | " << Md(s.haptic_force_max_n, "N") << " |\n\n"
     << "The paper's figures, from this run:\n\n"
     << "![distance](distance.png)\n\n![pose](pose.png)\n\n![trajectory](trajectory.png)\n\n"
     << "![trajectory, side](trajectory_side.png)\n\n"
     << "![accelerations](accelerations.png)\n\n![force](force.png)\n\n"
     << (haptic ? "![haptic](haptic.png)\n" : "(No haptic force figure, Fig. 11: the run had no operator at the stylus.)\n");
  if (s.has_treatment) {
    char line[480];
    std::snprintf(line, sizeof line,
                  "\n## Treatment map\n\n%s %.4f m2: treated %.1f %%; %s within %.2f +- %.0f %%: %.1f %%, under %.1f %%, "
                  "over %.1f %%. Of the treated %.1f cm2: within %.1f %%, under %.1f %%, over %.1f %% (docs/TREATMENT.md)\n\n"
                  "![treatment](treatment.png)\n\n![treatment band](treatment_band.png)\n",
                  s.treatment_has_area ? "Area to treat" : "Whole workpiece", s.treatment_area_m2, 100.0 * s.treatment_treated,
                  s.treatment_quantity.c_str(), s.treatment_target, 100.0 * s.treatment_band, 100.0 * s.treatment_within,
                  100.0 * s.treatment_under, 100.0 * s.treatment_over, 1e4 * s.treatment_treated_m2,
                  100.0 * s.treatment_treated_within, 100.0 * s.treatment_treated_under, 100.0 * s.treatment_treated_over);
    md << line;
  }
  return s;
}

}  // namespace avt::app
