#include "avt/app/treatment_run.h"

#include <algorithm>

#include <Eigen/Geometry>

#include "avt/base/error.h"
#include "avt/kinematics/rpy.h"
#include "placement.h"

namespace avt::app {

treatment::TreatmentParams TreatmentParamsOf(const config::CellConfig& cell) {
  const config::TreatmentConfig& c = cell.treatment;
  treatment::TreatmentParams p;
  p.pad_diameter = c.pad_diameter;
  p.contact_force = c.contact_force;
  p.reach = c.reach;
  p.element_size = c.element_size;
  p.pass_gap = c.pass_gap;
  if (!treatment::ParseQuantity(c.quantity, &p.band_quantity)) {
    throw ConfigError(cell.source.string(), "treatment.quantity", "unknown quantity '" + c.quantity + "'", c.line);
  }
  p.target = c.target;
  p.band = c.band;
  const Eigen::Isometry3d X_WB = ToIsometry(cell.workpiece.X_BO).inverse();
  for (const auto& b : c.area_B) p.area_W.push_back(X_WB * Eigen::Vector3d(b[0], b[1], b[2]));
  try {
    treatment::ValidateParams(p, cell.source.string());
  } catch (const ConfigError& e) {
    throw ConfigError(e.file(), e.field(), e.reason(), c.line);
  }
  return p;
}

treatment::ContactSample ContactSampleOf(const cell::PeriodRecord& r) {
  treatment::ContactSample s;
  s.t = r.t;
  s.tcp_B = Eigen::Vector3d(r.pose[0], r.pose[1], r.pose[2]);
  s.axis_B = kinematics::RotationFromRpy({r.pose[3], r.pose[4], r.pose[5]}).col(2);
  const auto& w = r.workpiece;
  s.X_BW = Eigen::Isometry3d::Identity();
  s.X_BW.translation() = Eigen::Vector3d(w[0], w[1], w[2]);
  const Eigen::Quaterniond q(w[3], w[4], w[5], w[6]);
  s.X_BW.linear() = q.norm() > 0.5 ? q.normalized().toRotationMatrix() : Eigen::Matrix3d::Identity();
  s.has_force = r.has_force;
  s.force_n = r.force_normal;
  return s;
}

void RebuildTreatment(const std::vector<cell::PeriodRecord>& periods, const config::CellConfig& cell,
                      treatment::TreatmentMap* map, size_t first, size_t end) {
  const Eigen::Isometry3d configured = ToIsometry(cell.workpiece.X_BO);
  const cell::PeriodRecord none;
  for (size_t i = first; i < std::min(end, periods.size()); ++i) {
    treatment::ContactSample s = ContactSampleOf(periods[i]);
    if (periods[i].workpiece == none.workpiece && periods[i].workpiece_version == 0) s.X_BW = configured;
    map->Add(s);
  }
}

TreatmentRecorder::TreatmentRecorder(treatment::TreatmentMap* map, treatment::MapExchange* out,
                                     std::filesystem::path save_file, double save_every_s)
    : map_(map), out_(out), file_(std::move(save_file)), every_s_(save_every_s) {}

void TreatmentRecorder::OnRecord(const cell::PeriodRecord& record) { map_->Add(ContactSampleOf(record)); }

void TreatmentRecorder::OnDrained() {
  if (out_) out_->Publish(*map_);
  if (every_s_ > 0.0 && !file_.empty() &&
      std::chrono::duration<double>(std::chrono::steady_clock::now() - last_save_).count() >= every_s_) {
    Save();
  }
}

bool TreatmentRecorder::Save() {
  last_save_ = std::chrono::steady_clock::now();
  if (file_.empty() || saved_version_ == map_->version()) return error_.empty();
  try {
    map_->Save(file_);
    saved_version_ = map_->version();
    error_.clear();
  } catch (const ConfigError& e) {
    error_ = e.what();
  }
  return error_.empty();
}

}  // namespace avt::app
