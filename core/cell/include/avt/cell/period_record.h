// What one control period leaves behind: a fixed-size record the loop fills (no formatting, no
// allocation), and the CSV log it becomes off the loop. The columns are named in the header line;
// readers find them by name (docs/CONFIG.md, "The run's log").
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <string>

#include "avt/abi/types.h"
#include "avt/safety/supervisor.h"

namespace avt::cell {

struct PeriodRecord {
  double t = 0.0;
  int joints = 0;
  std::array<double, AVT_MAX_JOINTS> q{};
  std::array<double, 6> pose{};          // x, y, z, roll, pitch, yaw of the tool
  std::array<double, 3> p_ref{};         // the reference the controller used
  std::array<double, 2> o_ref{};         // roll, pitch the controller aligns the tool to
  double d = 0.0;
  std::array<double, 3> normal{};
  double phi_d = 0.0;
  bool approach_active = false;
  bool has_force = false;                // a compensated F/T reading exists
  std::array<double, 3> force{};         // N, B: the surroundings' force on the tool
  std::array<double, 3> torque{};        // N m, B: about the sensor's origin
  double force_normal = 0.0;             // N: the pressing force along -n
  bool has_haptic_force = false;         // Eq. (10) is rendered
  std::array<double, 3> haptic_force{};  // N: Eq. (10)'s coupling force, applied
  std::array<double, 3> level_norm{};    // rad/s^2: |q_ddot| after each level
  char state[96] = {};                   // "engaged", "automatic" or "holding:<reason>" (no commas)
  safety::State indicator = safety::State::kFar;
  double tool_speed = 0.0;               // m/s
  bool has_stylus = false;               // a reference has arrived from the operator
  std::array<double, 3> stylus{};
  bool has_device = false;               // the cell has a haptic device
  std::array<double, 3> device_force{};  // N, D: what the stylus rendered
  double wall_penetration = 0.0;         // m
  bool has_vision = false;               // the cell has depth cameras
  bool intrusion = false;
  double fit_median = 0.0;               // m
  // the recording's, not the CSV's (docs/RECORDING.md)
  bool deadman = false;                  // the operator's deadman as the robot's site last received it
  bool has_raw_wrench = false;           // the F/T sensor's reading this period, before compensation
  std::array<double, 3> raw_force{};     // N, in the sensor's frame
  std::array<double, 3> raw_torque{};    // N m
  // the workpiece where vision has it this period (X_BW: x y z m, then the quaternion w x y z), and
  // the version that changes with each registration (the treatment map's pose: docs/TREATMENT.md)
  std::array<double, 7> workpiece{0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0};
  uint64_t workpiece_version = 0;
};

// Sets `record.state` from its parts (static or short text), commas and newlines replaced: the loop's
// way to fill it without allocating.
void SetRecordState(PeriodRecord* record, const char* prefix, const char* reason);

// The CSV log of a run: the header at Open, one line per record. Every write is checked; after an
// error nothing more is written and error() says what failed (the file and errno's text).
class CsvLog {
 public:
  CsvLog() = default;
  ~CsvLog();
  CsvLog(const CsvLog&) = delete;
  CsvLog& operator=(const CsvLog&) = delete;

  // Creates the file (and its folder); false with error() set when it cannot.
  bool Open(const std::filesystem::path& file, int joints);
  bool is_open() const { return file_ != nullptr; }
  bool Write(const PeriodRecord& record);
  // A line as it is (a '#' comment; the newline is added).
  bool WriteLine(const std::string& line);
  bool Flush();
  // Flushes and closes the file (the close checked too).
  bool Close();
  bool failed() const { return !error_.empty(); }
  const std::string& error() const { return error_; }
  uint64_t rows() const { return rows_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  bool Fail(const char* what);
  std::FILE* file_ = nullptr;
  std::filesystem::path path_;
  std::string error_;
  uint64_t rows_ = 0;
};

// The header line of a log of `joints` joints (no newline).
std::string CsvHeader(int joints);

}  // namespace avt::cell
