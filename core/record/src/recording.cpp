#include "avt/record/recording.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "avt/mcap/cdr.h"
#include "avt/mcap/mcap.h"
#include "avt/record/session_recorder.h"

namespace avt::record {

using mcap::CdrReader;

size_t Recording::PeriodAt(double t) const {
  const auto it = std::upper_bound(periods.begin(), periods.end(), t,
                                   [](double v, const cell::PeriodRecord& r) { return v < r.t; });
  return it == periods.begin() ? 0 : static_cast<size_t>(it - periods.begin()) - 1;
}

long Recording::CloudAt(double t) const {
  const auto it =
      std::upper_bound(clouds.begin(), clouds.end(), t, [](double v, const RecordedCloud& c) { return v < c.t; });
  return it == clouds.begin() ? -1 : static_cast<long>(it - clouds.begin()) - 1;
}

namespace {

// A sensor_msgs/PointCloud2 as the recorder writes it (x y z distance, FLOAT32, 16-byte points);
// false for any other layout.
bool DecodeCloud(const std::vector<uint8_t>& bytes, std::vector<render::CloudPoint>* points) {
  CdrReader c(bytes.data(), bytes.size());
  c.Time();
  c.String();  // frame
  const uint32_t height = c.U32(), width = c.U32(), fields = c.U32();
  if (!c.ok() || fields != 4) return false;
  const char* names[] = {"x", "y", "z", "distance"};
  for (uint32_t k = 0; k < 4; ++k) {
    const std::string name = c.String();
    const uint32_t offset = c.U32();
    const uint8_t type = c.U8();
    const uint32_t count = c.U32();
    if (name != names[k] || offset != 4 * k || type != 7 || count != 1) return false;
  }
  const bool big_endian = c.Bool();
  const uint32_t point_step = c.U32(), row_step = c.U32(), size = c.U32();
  const uint64_t n = static_cast<uint64_t>(height) * width;
  if (!c.ok() || big_endian || point_step != 16 || row_step != 16 * width || size != 16 * n) return false;
  points->resize(n);
  c.Raw(points->data(), size);
  return c.ok();
}

// The recording's /avteleop/period messages, decoded, in time order; `epoch` the wall clock of the
// run's t = 0 (the recorder stamps every message with it plus the run's time). false with `error`.
bool ReadPeriods(const std::filesystem::path& file, mcap::McapContent* content, std::vector<cell::PeriodRecord>* periods,
                 double* epoch, std::string* error) {
  if (!mcap::McapRead(file, content, error)) return false;
  const uint16_t period = content->ChannelOf("/avteleop/period");
  if (!period) {
    *error = file.string() + ": no /avteleop/period channel (not an avteleop recording)";
    return false;
  }
  *epoch = std::nan("");
  for (const auto& m : content->messages) {
    if (m.channel != period) continue;
    cell::PeriodRecord p;
    if (!DecodePeriodState(m.data.data(), m.data.size(), &p)) {
      *error = file.string() + ": a /avteleop/period message that does not decode (sequence " + std::to_string(m.sequence) + ")";
      return false;
    }
    if (std::isnan(*epoch)) *epoch = 1e-9 * static_cast<double>(m.log_time) - p.t;
    if (!periods->empty() && p.t < periods->back().t) {
      *error = file.string() + ": its periods go back in time (sequence " + std::to_string(m.sequence) + ")";
      return false;
    }
    periods->push_back(p);
  }
  if (periods->empty()) {
    *error = file.string() + ": no period in the recording";
    return false;
  }
  return true;
}

}  // namespace

bool RecordingToCsv(const std::filesystem::path& mcap, const std::filesystem::path& csv, std::string* error,
                    std::string* note) {
  mcap::McapContent content;
  std::vector<cell::PeriodRecord> periods;
  double epoch = 0.0;
  if (!ReadPeriods(mcap, &content, &periods, &epoch, error)) return false;
  if (!content.complete) *note = "the recording is incomplete (" + content.stopped + "): the report covers what it holds";
  cell::CsvLog log;
  if (!log.Open(csv, periods.front().joints)) {
    *error = log.error();
    return false;
  }
  for (const auto& r : periods) log.Write(r);
  if (!log.Close()) {
    *error = log.error();
    return false;
  }
  return true;
}

bool LoadRecording(const std::filesystem::path& file, Recording* out, std::string* error) {
  mcap::McapContent content;
  Recording r;
  double epoch = 0.0;
  if (!ReadPeriods(file, &content, &r.periods, &epoch, error)) return false;
  const uint16_t cloud = content.ChannelOf("/avteleop/cloud"), events = content.ChannelOf("/avteleop/events");
  if (!content.complete) r.note = "the recording is incomplete (" + content.stopped + "): it plays what it holds";
  for (const auto& [name, map] : content.metadata) {
    if (name != "avteleop") continue;
    for (const auto& [key, value] : map) {  // StringMap: key, value pairs
      if (key == "cell") r.cell_name = value;
      if (key == "cell_file") r.cell_file = value;
    }
  }
  for (const auto& m : content.messages) {  // the run's time of each: its log time against the epoch
    const double t = 1e-9 * static_cast<double>(m.log_time) - epoch;
    if (cloud && m.channel == cloud) {
      RecordedCloud c;
      c.t = t;
      if (!DecodeCloud(m.data, &c.points)) {
        *error = file.string() + ": a /avteleop/cloud message that is not the recorder's PointCloud2 (sequence " +
                 std::to_string(m.sequence) + ")";
        return false;
      }
      r.clouds.push_back(std::move(c));
    } else if (events && m.channel == events) {
      // rcl_interfaces/Log: stamp, level, name, msg, file, function, line
      CdrReader c(m.data.data(), m.data.size());
      c.Time();
      c.U8();
      const std::string name = c.String(), msg = c.String();
      if (c.ok()) r.events.push_back({t, name.empty() ? msg : name + ": " + msg});
    }
  }
  std::stable_sort(r.clouds.begin(), r.clouds.end(), [](const auto& a, const auto& b) { return a.t < b.t; });
  *out = std::move(r);
  return true;
}

}  // namespace avt::record
