// A recording read back for playback (`avteleop replay F.mcap`, docs/RECORDING.md): its periods,
// vision's clouds and its events on the run's time axis, and the cell it was made on. A file cut
// short (killed, a power cut) gives what it holds, with `note` saying so; one that is not an
// avteleop recording, or whose periods do not decode, is an error naming the file.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "avt/cell/period_record.h"
#include "avt/render/renderer.h"

namespace avt::record {

struct RecordedCloud {
  double t = 0.0;  // the run's time (s)
  std::vector<render::CloudPoint> points;
};

struct RecordedEvent {
  double t = 0.0;
  std::string text;  // the source and its message, as the run logged it
};

struct Recording {
  std::vector<cell::PeriodRecord> periods;  // in time order
  std::vector<RecordedCloud> clouds;        // in time order
  std::vector<RecordedEvent> events;
  std::string cell_name;                    // the metadata's "cell", "cell_file"
  std::filesystem::path cell_file;
  std::string note;                         // non-empty: the recording is incomplete (why)

  double start() const { return periods.empty() ? 0.0 : periods.front().t; }
  double end() const { return periods.empty() ? 0.0 : periods.back().t; }
  // The last period at or before t (the first one before the start). [periods not empty]
  size_t PeriodAt(double t) const;
  // The last cloud at or before t; -1 when none.
  long CloudAt(double t) const;
};

// false with `error` (the file and what is wrong).
bool LoadRecording(const std::filesystem::path& file, Recording* out, std::string* error);

}  // namespace avt::record
