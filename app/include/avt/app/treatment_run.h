// The treatment map of a run (core/treatment, docs/TREATMENT.md): its parameters from the cell's
// [treatment], the contact sample of a period's record, and the journal's sink that feeds the map
// off the control loop (the writer thread on the wall clock, between periods in simulated time).
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>
#include <filesystem>
#include <string>

#include "avt/cell/journal.h"
#include "avt/config/cell_config.h"
#include "avt/record/recording.h"
#include "avt/treatment/exchange.h"
#include "avt/treatment/treatment_map.h"

namespace avt::app {

// [treatment] as the map's parameters; the area moved into the workpiece's frame at its configured
// pose. Throws avt::ConfigError naming the cell file, the field and the section's line.
treatment::TreatmentParams TreatmentParamsOf(const config::CellConfig& cell);

// What the map needs of one period: the tool (its position and z axis), the pressing force, the
// workpiece where vision had it.
treatment::ContactSample ContactSampleOf(const cell::PeriodRecord& record);

// The map of a recorded session, rebuilt from its periods (`avteleop report F.mcap`, the replay):
// the same periods make the same map as the run did. A recording made before the periods carried
// the workpiece's pose places it at the cell's configured pose.
void RebuildTreatment(const std::vector<cell::PeriodRecord>& periods, const config::CellConfig& cell,
                      treatment::TreatmentMap* map, size_t first = 0, size_t end = SIZE_MAX);

class TreatmentRecorder final : public cell::JournalSink {
 public:
  // `out` (may be null): published for the GUI after each drain. `save_file` (may be empty): saved
  // there every `save_every_s` of wall time (0: only by Save()).
  TreatmentRecorder(treatment::TreatmentMap* map, treatment::MapExchange* out, std::filesystem::path save_file,
                    double save_every_s);
  void OnRecord(const cell::PeriodRecord& record) override;
  void OnEvent(const cell::JournalEvent&) override {}
  void OnDrained() override;
  // Saves now (when a file is set); false with error() set when it could not.
  bool Save();
  const std::string& error() const { return error_; }

 private:
  treatment::TreatmentMap* map_;
  treatment::MapExchange* out_;
  std::filesystem::path file_;
  double every_s_;
  std::chrono::steady_clock::time_point last_save_ = std::chrono::steady_clock::now();
  uint64_t saved_version_ = 0;
  std::string error_;
};

}  // namespace avt::app
