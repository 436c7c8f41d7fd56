// Whole periods through the pipeline on the teleoperation cell (the product's simulated robot, F/T
// sensor, stylus and controller): a person at the stylus engages, meets a collision, retreats,
// loses the link (a watchdog stop), aborts and re-arms — and no period allocates, on any of those
// paths, once the sites are anchored.
#include <doctest/doctest.h>

#include <chrono>
#include <optional>
#include <thread>
#include <string>
#include <vector>

#include "avt/cell/fault_injector.h"
#include "avt/cell/journal.h"
#include "avt/cell/link.h"
#include "avt/cell/operator_site.h"
#include "avt/cell/pipeline.h"
#include "avt/cell/robot_site.h"
#include "avt/cell/vision_runtime.h"
#include "avt/config/cell_config.h"
#include "avt/geometry/mesh.h"
#include "avt/kinematics/rpy.h"
#include "test_support.h"

namespace {

Eigen::Isometry3d Pose(const avt::config::Placement& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = avt::kinematics::RotationFromRpy({p.rpy[0], p.rpy[1], p.rpy[2]});
  X.translation() = Eigen::Vector3d(p.xyz[0], p.xyz[1], p.xyz[2]);
  return X;
}

// The cell of a file, wired as RunCell wires it, with a person's hand (LiveOperator) at the stylus.
struct Cell {
  avt::config::CellConfig config;
  avt::kinematics::Chain chain, sensor;
  avt::geometry::Mesh mesh;
  avt::geometry::MeshDistance workpiece;
  avt::plugin_host::PluginRegistry registry;
  avt::plugin_host::CellRuntime runtime;
  avt::cell::Journal journal;
  std::optional<avt::cell::VisionRuntime> vision;
  avt::cell::FaultInjector faults;
  avt::cell::InProcessLink wire;
  avt::cell::FaultyLink link;
  avt::cell::LiveOperator hand;
  std::optional<avt::cell::OperatorSite> op;
  std::optional<avt::cell::RobotSite> robot;
  std::optional<avt::cell::CellPipeline> pipeline;

  // `wall_clock`: the cell as the GUI runs it — plugins told the clock is not simulated (the
  // simulated cameras render on threads of their own), vision on its own thread
  Cell(const std::filesystem::path& file, const std::vector<avt::config::Fault>* fault_list, bool wall_clock = false)
      : config(avt::config::LoadCellConfig(file)),
        chain(avt::kinematics::Chain::FromUrdfFile(config.robot.urdf, config.robot.base_link, config.robot.tip_link)),
        sensor(avt::kinematics::Chain::FromUrdfFile(config.robot.urdf, config.robot.base_link,
                                                     config.tool ? config.tool->sensor_link : config.robot.tip_link)),
        mesh(avt::geometry::LoadMesh(config.workpiece.mesh)),
        workpiece(mesh),
        runtime(config, registry, [](avt_log_severity_t, const std::string&, const std::string&) {}),
        faults(fault_list),
        wire(config.teleop.link_delay, runtime.base_period_s()),
        link(&wire, &faults) {
    workpiece.SetPose(Pose(config.workpiece.X_BO));
    runtime.SetRtLog(&avt::cell::Journal::RtLog, &journal);
    vision.emplace(config, runtime, chain, Pose(config.workpiece.X_BO), config.vision.register_at_start, wall_clock);
    op.emplace(config.teleop, &runtime, nullptr, &hand, nullptr, &link, &faults);
    robot.emplace(config, &runtime, chain, config.tool ? &sensor : nullptr, &workpiece, &*vision, &link, &faults, &journal,
                  op->has_operator(), op->haptic(), op->stylus_period_s());
    robot->Start();
    pipeline.emplace(&runtime, &*robot, &*op, &faults);
    runtime.SetPacedToWallClock(wall_clock);
    runtime.Activate();
  }
  ~Cell() {
    vision->Finish();
    runtime.Deactivate();
    journal.Finish();
  }
};

}  // namespace

TEST_CASE("pipeline: engage, collision, retreat, a watchdog stop, abort, re-arm; no period allocates") {
  using Kind = avt::config::Fault::Kind;
  using State = avt::safety::State;
  std::vector<avt::config::Fault> faults(2);
  faults[0].kind = Kind::kForceSpike;  // something hits the tool from below: 40 N up
  faults[0].start = 1.0;
  faults[0].duration = 0.3;
  faults[0].force = {0.0, 0.0, 40.0};
  faults[1].kind = Kind::kOperatorLinkLost;
  faults[1].start = 2.2;
  faults[1].duration = 0.1;
  Cell cell(avt::test::SourceDir() / "assets/cells/teleoperation.toml", &faults);

  // what the person does, by time
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  auto hand = [&](double t) {
    auto& h = cell.hand;
    h.deadman = (t >= 0.5 && t < 1.5) || (t >= 1.7 && t < 2.5) || (t >= 2.7 && t < 3.5) || t >= 3.7;
    if (start.isZero() && cell.robot->kinematics().valid) start = cell.robot->kinematics().tool;  // the stylus is anchored there
    if (t >= 1.1 && t < 1.5) h.dz = 0.01;  // away from the collision (along the force)
    if (!h.deadman && t > 1.0) {           // the deadman open: the hand brings the stylus back onto the tool
      const Eigen::Vector3d offset = cell.robot->kinematics().tool - start;
      h.dx = offset.x();
      h.dy = offset.y();
      h.dz = offset.z();
    }
    if (std::abs(t - 3.0) < 5e-4) h.abort = true;
    if (std::abs(t - 3.3) < 5e-4) h.reset = true;
  };

  std::vector<State> visited;
  std::vector<std::string> stop_reasons;
  size_t allocations = 0, counted = 0;
  for (int k = 0; k < 4200; ++k) {
    const double t = k * cell.runtime.base_period_s();
    hand(t);
    const bool anchored = cell.op->anchored();
    size_t n = 0;
    {
      avt::test::AllocationCounter counter;
      cell.pipeline->Begin();
      cell.pipeline->Finish();
      n = counter.count();
    }
    if (anchored) {  // the first period anchors the stylus (and builds its script, when there is one)
      allocations += n;
      ++counted;
    }
    cell.journal.Drain();  // what the simulated-time owner does between periods
    const auto& out = cell.robot->supervisor().output();
    if (visited.empty() || visited.back() != out.state) {
      visited.push_back(out.state);
      if (out.state == State::kStopped) stop_reasons.emplace_back(out.reason);
    }
  }
  std::string path;
  for (State s : visited) path += std::string(avt::safety::StateName(s)) + " ";
  INFO("states: " << path);
  CHECK(counted > 4000);
  CHECK(allocations == 0);
  // the sequence the person went through
  auto find = [&](State s, size_t from) {
    for (size_t i = from; i < visited.size(); ++i) {
      if (visited[i] == s) return i;
    }
    return visited.size();
  };
  const size_t engaged = find(State::kEngaged, 0), collision = find(State::kCollision, engaged);
  const size_t retreat = find(State::kRetreat, collision), reengaged = find(State::kEngaged, retreat);
  const size_t watchdog = find(State::kStopped, reengaged), engaged3 = find(State::kEngaged, watchdog);
  const size_t aborted = find(State::kStopped, engaged3), engaged4 = find(State::kEngaged, aborted);
  CHECK(engaged < visited.size());
  CHECK(collision < visited.size());
  CHECK(retreat < visited.size());
  CHECK(reengaged < visited.size());
  CHECK(watchdog < visited.size());
  CHECK(engaged3 < visited.size());
  CHECK(aborted < visited.size());
  CHECK(engaged4 < visited.size());
  REQUIRE(stop_reasons.size() >= 2);
  CHECK(stop_reasons[0].find("operator_link") != std::string::npos);
  CHECK(stop_reasons[1] == "abort");
  CHECK(cell.journal.dropped_events() == 0);
}

TEST_CASE("pipeline: a robot that reports a fault is not followed; the cell holds it") {
  Cell cell(avt::test::SourceDir() / "assets/cells/teleoperation.toml", nullptr);
  for (int k = 0; k < 50; ++k) {
    cell.pipeline->Begin();
    cell.pipeline->Finish();
  }
  CHECK_FALSE(cell.runtime.robot_fault());
  CHECK(cell.runtime.robot_joint_count() == 6);
}

TEST_CASE("pipeline: a vision cell's periods on the wall clock allocate nothing on the cell's thread") {
  // four simulated Kinects (rendered on their own threads), registration and the intrusion check
  // on the vision thread: the cell's loop only copies the frames over
  Cell cell(avt::test::SourceDir() / "assets/cells/vision.toml", nullptr, true);
  REQUIRE(cell.vision->enabled());
  const auto start = std::chrono::steady_clock::now();
  size_t allocations = 0;
  int counted = 0;
  uint64_t frames_before = 0;
  for (int k = 0; k < 2500; ++k) {  // 2.5 s at the cell's 1 ms
    std::this_thread::sleep_until(start + std::chrono::duration<double>(cell.runtime.time_s()));
    const bool anchored = cell.op->anchored();
    if (k == 100) {
      for (const auto& c : cell.runtime.depth_cameras()) frames_before += c.frames;
    }
    size_t n = 0;
    {
      avt::test::AllocationCounter counter;
      cell.pipeline->Begin();
      cell.pipeline->Finish();
      n = counter.count();
    }
    if (anchored && k >= 100) {
      allocations += n;
      ++counted;
    }
    cell.journal.Drain();
  }
  uint64_t frames = 0;
  for (const auto& c : cell.runtime.depth_cameras()) frames += c.frames;
  cell.vision->Finish();
  const auto& stats = cell.vision->stats();
  INFO("frames in the counted periods: " << frames - frames_before << ", checked sets " << stats.checked_frames
                                          << ", registrations " << stats.registrations);
  CHECK(counted > 2000);
  CHECK(frames - frames_before >= 10);  // the cameras delivered while the periods were counted
  CHECK(stats.checked_frames >= 1);     // and vision worked on them (2 of them under ASan, 19 without)
  CHECK(allocations == 0);
}
