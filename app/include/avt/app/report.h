// `avteleop report LOG.csv --out DIR`: the figures and numbers of a run, in the manner of the
// paper's Figs. 9-13 and 20, from the CSV log of `avteleop run`.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace avt::app {

struct ReportOptions {
  double eps_d = 0.002;  // m, the approach margin drawn on the distance plot
};

// What summary.json holds (NaN-free; nullopt is written as null where a quantity does not apply).
struct ReportSummary {
  double duration_s = 0.0;
  double min_distance_mm = 0.0;
  double constraint_active_s = 0.0;
  std::optional<double> orientation_rms_deg, orientation_max_deg;
  std::optional<double> xy_tracking_rms_mm;
  std::optional<double> path_deviation_max_mm, path_deviation_std_mm;
  std::optional<double> contact_force_mean_n, contact_force_max_n, contact_force_range_n;
  std::optional<double> haptic_force_max_n;  // the log has no haptic columns yet
};

// Reads the log, writes DIR/summary.json, DIR/report.md and the PNG figures. Throws
// avt::ConfigError naming the log (and the line) when it is not a log of `avteleop run`.
ReportSummary WriteReport(const std::filesystem::path& log, const std::filesystem::path& out_dir,
                          const ReportOptions& options = {});

}  // namespace avt::app
