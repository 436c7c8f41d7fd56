#include "avt/cell/period_record.h"

#include <cerrno>
#include <cstring>
#include <system_error>

namespace avt::cell {

void SetRecordState(PeriodRecord* record, const char* prefix, const char* reason) {
  size_t n = 0;
  const size_t cap = sizeof record->state - 1;
  for (const char* part : {prefix, reason}) {
    for (const char* c = part ? part : ""; *c && n < cap; ++c) record->state[n++] = (*c == ',' || *c == '\n') ? ';' : *c;
  }
  record->state[n] = '\0';
}

std::string CsvHeader(int joints) {
  std::string h = "t";
  for (int i = 0; i < joints; ++i) h += ",q" + std::to_string(i + 1);
  h += ",x,y,z,roll,pitch,yaw,x_ref,y_ref,z_ref,roll_ref,pitch_ref,d,nx,ny,nz,phi_d,approach_active,fx,fy,fz,"
       "force_normal,haptic_fx,haptic_fy,haptic_fz,qdd_level1,qdd_level2,qdd_level3,state,indicator,tool_speed,"
       "stylus_x,stylus_y,stylus_z,device_fx,device_fy,device_fz,wall_penetration,intrusion,fit_median,tx,ty,tz";
  return h;
}

CsvLog::~CsvLog() {
  if (file_) std::fclose(file_);
}

bool CsvLog::Fail(const char* what) {
  if (error_.empty()) error_ = std::string(what) + " " + path_.string() + ": " + std::strerror(errno);
  if (file_) std::fclose(file_);
  file_ = nullptr;
  return false;
}

bool CsvLog::Open(const std::filesystem::path& file, int joints) {
  path_ = file;
  std::error_code ec;
  if (!file.parent_path().empty()) std::filesystem::create_directories(file.parent_path(), ec);
  file_ = std::fopen(file.c_str(), "w");
  if (!file_) return Fail("cannot write the log");
  const std::string header = CsvHeader(joints) + "\n";
  if (std::fwrite(header.data(), 1, header.size(), file_) != header.size()) return Fail("cannot write the log");
  return true;
}

namespace {

// Appends to a fixed buffer; formatting stays in the buffer's bounds.
struct Line {
  char text[1536];
  size_t n = 0;
  template <typename... A>
  void Add(const char* format, A... args) {
    if (n >= sizeof text) return;
    const int w = std::snprintf(text + n, sizeof text - n, format, args...);
    if (w > 0) n = std::min(sizeof text, n + static_cast<size_t>(w));
  }
};

}  // namespace

bool CsvLog::Write(const PeriodRecord& r) {
  if (!file_) return false;
  Line l;
  l.Add("%f", r.t);
  for (int i = 0; i < r.joints; ++i) l.Add(",%.6f", r.q[static_cast<size_t>(i)]);
  l.Add(",%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%d,", r.pose[0], r.pose[1],
        r.pose[2], r.pose[3], r.pose[4], r.pose[5], r.p_ref[0], r.p_ref[1], r.p_ref[2], r.o_ref[0], r.o_ref[1], r.d,
        r.normal[0], r.normal[1], r.normal[2], r.phi_d, r.approach_active ? 1 : 0);
  if (r.has_force) {
    l.Add("%.4f,%.4f,%.4f,%.4f,", r.force[0], r.force[1], r.force[2], r.force_normal);
  } else {
    l.Add(",,,,");
  }
  if (r.has_haptic_force) {
    l.Add("%.4f,%.4f,%.4f,", r.haptic_force[0], r.haptic_force[1], r.haptic_force[2]);
  } else {
    l.Add(",,,");
  }
  l.Add("%.5f,%.5f,%.5f,%s,%s,%.5f,", r.level_norm[0], r.level_norm[1], r.level_norm[2], r.state,
        safety::StateName(r.indicator), r.tool_speed);
  if (r.has_stylus) {
    l.Add("%.6f,%.6f,%.6f,", r.stylus[0], r.stylus[1], r.stylus[2]);
  } else {
    l.Add(",,,");
  }
  if (r.has_device) {
    l.Add("%.4f,%.4f,%.4f,%.6f,", r.device_force[0], r.device_force[1], r.device_force[2], r.wall_penetration);
  } else {
    l.Add(",,,,");
  }
  if (r.has_vision) {
    l.Add("%d,%.5f,", r.intrusion ? 1 : 0, r.fit_median);
  } else {
    l.Add(",,");
  }
  if (r.has_force) {
    l.Add("%.4f,%.4f,%.4f\n", r.torque[0], r.torque[1], r.torque[2]);
  } else {
    l.Add(",,\n");
  }
  if (std::fwrite(l.text, 1, l.n, file_) != l.n) return Fail("cannot write the log");
  ++rows_;
  return true;
}

bool CsvLog::WriteLine(const std::string& line) {
  if (!file_) return false;
  const std::string text = line + "\n";
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) return Fail("cannot write the log");
  return true;
}

bool CsvLog::Flush() {
  if (!file_) return false;
  if (std::fflush(file_) != 0) return Fail("cannot write the log");
  return true;
}

bool CsvLog::Close() {
  if (!file_) return !failed();
  if (std::fflush(file_) != 0) return Fail("cannot write the log");
  const int closed = std::fclose(file_);
  file_ = nullptr;
  if (closed != 0) return Fail("cannot close the log");
  return true;
}

}  // namespace avt::cell
