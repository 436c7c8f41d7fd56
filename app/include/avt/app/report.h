// `avteleop report LOG.csv --out DIR`: the figures and numbers of a run, in the manner of the
// paper's Figs. 9-13 and 20, from the CSV log of `avteleop run`.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

namespace avt::app {

struct ReportOptions {
  double eps_d = 0.002;  // m, the approach margin drawn on the distance plot
  // the run's treatment map (docs/TREATMENT.md); empty: LOG.treatment beside the log, if it is there
  std::filesystem::path treatment_map;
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
  // the treatment map's coverage (fractions of the area to treat, or of the whole workpiece)
  bool has_treatment = false;
  bool treatment_has_area = false;
  double treatment_area_m2 = 0.0, treatment_treated = 0.0, treatment_within = 0.0, treatment_under = 0.0,
         treatment_over = 0.0;
  double treatment_target = 0.0, treatment_band = 0.0, treatment_max_force_time = 0.0;
  double treatment_treated_m2 = 0.0;  // the treated part, and how it sits against the band
  double treatment_treated_within = 0.0, treatment_treated_under = 0.0, treatment_treated_over = 0.0;
  std::string treatment_quantity;
  std::filesystem::path treatment_map;  // the file it was read from
};

// Reads the log, writes DIR/summary.json, DIR/report.md and the PNG figures (with the treatment
// map: treatment.png, the band quantity's value, and treatment_band.png, the target band). Throws
// avt::ConfigError naming the log (and the line) when it is not a log of `avteleop run`.
ReportSummary WriteReport(const std::filesystem::path& log, const std::filesystem::path& out_dir,
                          const ReportOptions& options = {});

}  // namespace avt::app
