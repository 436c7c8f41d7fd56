// One base period of a whole cell, in order — the real-time path, the same in a headless run, the
// GUI's cell thread and the tests:
//
//   FaultInjector::Begin -> CellRuntime::BeginStep (devices, reads) -> RobotSite::Sense
//   [between Begin and Finish the period's depth frames are readable: the recorder's moment]
//   -> OperatorSite::Step -> RobotSite::Act -> CellRuntime::EndStep (controller, command)
//   -> RobotSite::Record (the period's record into the Journal, when the controller ran)
//
// What is not real-time (draining the journal in simulated time, the GUI's callback, recording
// frames to files) is the caller's, outside these calls.
#pragma once

#include "avt/cell/fault_injector.h"
#include "avt/cell/operator_site.h"
#include "avt/cell/robot_site.h"
#include "avt/plugin_host/cell_runtime.h"

namespace avt::cell {

class CellPipeline {
 public:
  // `op` null: the operator's site runs elsewhere (`avteleop cell`: its commands come over the link).
  CellPipeline(plugin_host::CellRuntime* runtime, RobotSite* robot, OperatorSite* op, FaultInjector* faults)
      : runtime_(*runtime), robot_(*robot), op_(op), faults_(*faults) {}

  // The first half of a period; false when the robot has given no state yet (the period is over:
  // Finish() is still to be called and only ends it).
  bool Begin() {
    faults_.Begin(static_cast<double>(runtime_.tick()) * runtime_.base_period_s());  // the time BeginStep sets
    runtime_.BeginStep();
    t_ = runtime_.time_s();
    sensed_ = robot_.Sense(t_);
    return sensed_;
  }
  // The second half; true when the controller ran and the period's record was made.
  bool Finish() {
    if (!sensed_) {
      runtime_.EndStep();
      return false;
    }
    if (op_) op_->Step(t_);
    robot_.Act(t_);
    runtime_.EndStep();
    return robot_.Record(t_, [this](PeriodRecord* r) {
      if (op_) op_->FillRecord(r);
    });
  }
  double time_s() const { return t_; }

 private:
  plugin_host::CellRuntime& runtime_;
  RobotSite& robot_;
  OperatorSite* op_;
  FaultInjector& faults_;
  double t_ = 0.0;
  bool sensed_ = false;
};

}  // namespace avt::cell
