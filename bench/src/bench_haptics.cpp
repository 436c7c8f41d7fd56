// The haptic loop's timing under load: the 1 kHz loop on its thread (the HapticRenderer with the
// door's wall at the teleoperation cell's scale, a simulated stylus), while a control thread runs
// the TaskPriorityController every 10 ms and a render-load thread keeps a core busy 25 ms of every
// 33 ms frame (distance queries over a cloud: a stand-in for the renderer until issue 6's exists).
// Two cores here: three busy threads share them. Printed: the loop's period p50/p99/max and how
// many periods overran 1.5 ms, without and with SCHED_FIFO.
#include <atomic>
#include <cmath>
#include <random>

#include "avt/control/task_priority_controller.h"
#include "avt/geometry/door_panel.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/haptics/haptic_loop.h"
#include "bench.h"
#include "render_load.h"

namespace avt::bench {

namespace {

// the hand circles 2 cm over the door and presses into it every other second
Eigen::Vector3d CirclingHand(double t) {
  return {0.02 * std::cos(t), 0.02 * std::sin(t), std::fmod(t, 2.0) < 1.0 ? 0.002 : -0.004};
}

struct Result {
  double p50_ms, p99_ms, max_ms, overrun_percent;
  size_t periods;
  bool realtime;
  uint64_t control_steps, render_frames;
};

Result RunOnce(bool realtime, double seconds) {
  const geometry::DoorPanel door;
  const geometry::MeshDistance surface(door.MakeMesh());
  haptics::WorkspaceMapping mapping(Eigen::Matrix3d::Identity(), 4.0);
  mapping.Anchor(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, door.Height(0, 0)));
  haptics::HapticRenderer renderer({}, mapping, &surface);
  haptics::SimulatedStylusDevice device(&CirclingHand);
  haptics::HapticLoop loop(&renderer, &device, 0.001);

  std::atomic<bool> stop{false};
  std::atomic<uint64_t> control_steps{0}, render_frames{0};
  // the control loop: 100 Hz, one controller step, the tool to the haptic loop, the stylus back
  std::thread control([&] {
    const auto kr6 = kinematics::Chain::FromUrdfFile(
        std::string(AVT_SOURCE_DIR) + "/assets/robots/kr6r900sixx/kr6r900sixx.urdf", "base_link", "polisher_tcp", 6);
    control::TaskPriorityController controller(kr6, {});
    control::ControllerInput in;
    in.q = kinematics::JointVector(6);
    in.q << 0.1, -1.4, 1.5, 0.2, 1.3, -0.3;
    in.q_dot = kinematics::JointVector::Zero(6);
    controller.Reset(in.q, in.q_dot);
    control::ControllerOutput out;
    in.reference_valid = in.vision_valid = true;
    in.d = 0.01;
    in.n = -Eigen::Vector3d::UnitZ();
    auto next = std::chrono::steady_clock::now();
    haptics::StylusSample stylus;
    for (double t = 0.0; !stop.load(); t += 0.01) {
      next += std::chrono::milliseconds(10);
      std::this_thread::sleep_until(next);
      loop.Stylus(&stylus);
      in.time_s = in.robot_stamp_s = in.vision_stamp_s = in.reference_stamp_s = t;
      in.p_ref = kr6.ForwardKinematics(in.q).translation();
      controller.Step(in, &out);
      in.q = out.q_c;
      in.q_dot = out.q_dot_c;
      loop.SetTool({Eigen::Vector3d(0, 0, door.Height(0, 0) + 0.002), Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                    t, true});
      loop.SetCommand({true, 1.0});
      control_steps.fetch_add(1);
    }
  });
  // the render load: 25 ms busy of every 33 ms
  std::thread render([&] { RenderLoad(surface, stop, &render_frames); });
  const size_t expected = static_cast<size_t>(seconds * 1000.0);
  loop.Start(realtime, expected + 100);
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  loop.Stop();
  stop.store(true);
  control.join();
  render.join();

  std::vector<double> p = loop.periods();
  Result r{};
  r.periods = p.size();
  r.realtime = loop.realtime_granted();
  r.control_steps = control_steps.load();
  r.render_frames = render_frames.load();
  if (p.empty()) return r;
  size_t over = 0;
  for (double x : p) over += x > 0.0015;
  std::sort(p.begin(), p.end());
  r.p50_ms = 1e3 * p[p.size() / 2];
  r.p99_ms = 1e3 * p[p.size() * 99 / 100];
  r.max_ms = 1e3 * p.back();
  r.overrun_percent = 100.0 * static_cast<double>(over) / static_cast<double>(p.size());
  return r;
}

void Print(const char* name, const Result& r) {
  std::printf("%-28s period p50 %.3f ms  p99 %.3f ms  max %.3f ms  over 1.5 ms %.2f%%  (%zu periods; SCHED_FIFO %s; "
              "control %llu steps, render %llu frames)\n",
              name, r.p50_ms, r.p99_ms, r.max_ms, r.overrun_percent, r.periods, r.realtime ? "granted" : "not granted",
              static_cast<unsigned long long>(r.control_steps), static_cast<unsigned long long>(r.render_frames));
}

}  // namespace

int BenchHaptics() {
  std::printf("haptics: the 1 kHz haptic loop (renderer with the door's wall, scale 4) while a 100 Hz control\n"
              "thread steps the controller and a render-load thread is busy 25 ms of every 33 ms\n");
  std::printf("machine: %u hardware threads; 10 s per run\n", std::thread::hardware_concurrency());
  Print("normal scheduling", RunOnce(false, 10.0));
  Print("SCHED_FIFO requested", RunOnce(true, 10.0));
  return 0;
}

}  // namespace avt::bench
