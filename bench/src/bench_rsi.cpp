// KUKA RSI's reply time: the PC's network thread (org.avteleop.kuka.rsi's RsiClient) against the
// simulated controller (the RsiSimulator behind `avteleop-sim rsi`) on loopback, one 4 ms cycle
// after another, while a control thread steps the TaskPriorityController and writes a command
// every 10 ms and a render-load thread keeps a core busy 25 ms of every 33 ms (as the haptics
// bench). The reply time runs from the kernel's arrival stamp of the telegram to the answer's
// send (a thread woken late counts against itself). Printed: p50/p99/max, answers over 0.5 ms
// and over 1 ms, and what the controller counted late.
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "avt/control/task_priority_controller.h"
#include "avt/geometry/door_panel.h"
#include "avt/geometry/mesh_distance.h"
#include "avt/kuka/rsi_client.h"
#include "avt/kuka/rsi_simulator.h"
#include "bench.h"
#include "render_load.h"

namespace avt::bench {

namespace {

double Clock(void*) { return kuka::RsiClient::WallNow(); }

}  // namespace

int BenchRsi(long cycles) {
  std::printf("rsi: KUKA RSI at 4 ms against the simulated controller (loopback), with a 100 Hz control\n"
              "thread and a render-load thread busy 25 ms of every 33 ms; %ld cycles (%.0f s)\n",
              cycles, cycles * 0.004);
  std::printf("machine: %u hardware threads\n", std::thread::hardware_concurrency());
  kuka::RsiClientConfig cc;
  cc.bind_address = "127.0.0.1";
  cc.port = 0;
  kuka::RsiClient client;
  std::string error;
  if (!client.Open(cc, &error)) {
    std::fprintf(stderr, "rsi: %s\n", error.c_str());
    return 1;
  }
  kuka::RsiSimConfig sc;
  sc.client_port = client.local_port();
  sc.duration_s = static_cast<double>(cycles) * 0.004 + 0.5;
  kuka::RsiSimulator sim;
  if (!sim.Open(sc, &error)) {
    std::fprintf(stderr, "rsi: %s\n", error.c_str());
    return 1;
  }
  client.Start(&Clock, nullptr);
  std::atomic<bool> stop{false};
  std::thread controller_thread, render_thread;
  std::thread sim_thread([&] { sim.Run(stop); });
  if (!client.WaitForRobot(2.0)) {
    std::fprintf(stderr, "rsi: no telegram from the simulated controller\n");
    stop = true;
    sim_thread.join();
    return 1;
  }
  // the control loop: the controller's step every 10 ms, its command to the robot
  controller_thread = std::thread([&] {
    const auto kr6 = kinematics::Chain::FromUrdfFile(
        std::string(AVT_SOURCE_DIR) + "/assets/robots/kr6r900sixx/kr6r900sixx.urdf", "base_link", "polisher_tcp", 6);
    control::TaskPriorityController controller(kr6, {});
    kuka::RsiState s;
    client.ReadState(&s);
    control::ControllerInput in;
    in.q = kinematics::JointVector(6);
    for (int i = 0; i < 6; ++i) in.q[i] = s.q[i];
    in.q_dot = kinematics::JointVector::Zero(6);
    controller.Reset(in.q, in.q_dot);
    control::ControllerOutput out;
    in.reference_valid = in.vision_valid = true;
    in.d = 0.05;
    in.n = -Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d start = kr6.ForwardKinematics(in.q).translation();
    auto next = std::chrono::steady_clock::now();
    for (double t = 0.0; !stop.load(); t += 0.01) {
      next += std::chrono::milliseconds(10);
      std::this_thread::sleep_until(next);
      if (client.ReadState(&s)) {
        for (int i = 0; i < 6; ++i) in.q[i] = s.q[i];
      }
      in.time_s = in.robot_stamp_s = in.vision_stamp_s = in.reference_stamp_s = t;
      in.p_ref = start + Eigen::Vector3d(0.05 * std::sin(0.5 * t), 0.05 * std::cos(0.5 * t) - 0.05, 0.0);
      controller.Step(in, &out);
      kuka::RsiCommand c;
      for (int i = 0; i < 6; ++i) {
        c.q[i] = out.q_c[i];
        c.q_dot[i] = out.q_dot_c[i];
      }
      c.stamp_s = Clock(nullptr);
      client.WriteCommand(c);
    }
  });
  const geometry::DoorPanel door;
  const geometry::MeshDistance surface(door.MakeMesh());
  render_thread = std::thread([&] { RenderLoad(surface, stop); });
  while (client.stats().answers < static_cast<uint64_t>(cycles)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    kuka::RsiSimStatus st;
    if (sim.Status(&st) && st.stopped) break;
  }
  stop = true;
  controller_thread.join();
  render_thread.join();
  sim_thread.join();
  client.Stop();

  std::vector<uint64_t> bins(kuka::RsiClient::kHistogramBins);
  client.ReplyHistogram(bins.data());
  uint64_t total = 0;
  for (uint64_t b : bins) total += b;
  auto percentile = [&](double p) {
    const auto target = static_cast<uint64_t>(std::ceil(p * static_cast<double>(total)));
    uint64_t seen = 0;
    for (size_t i = 0; i < bins.size(); ++i) {
      seen += bins[i];
      if (seen >= target) return static_cast<double>(i);
    }
    return static_cast<double>(bins.size());
  };
  uint64_t over_half = 0, over_one = 0;
  for (size_t i = 500; i < bins.size(); ++i) over_half += bins[i];
  for (size_t i = 1000; i < bins.size(); ++i) over_one += bins[i];
  const kuka::RsiStats s = client.stats();
  kuka::RsiSimStatus st;
  sim.Status(&st);
  std::printf("reply (kernel arrival to answer sent): p50 %.0f us  p99 %.0f us  max %.3f ms  over 0.5 ms: %llu  over 1 ms: "
              "%llu  (%llu answers; SCHED_FIFO %s)\n",
              percentile(0.5), percentile(0.99), s.max_reply_s * 1e3, static_cast<unsigned long long>(over_half),
              static_cast<unsigned long long>(over_one), static_cast<unsigned long long>(total),
              client.realtime_granted() ? "granted" : "not granted");
  std::printf("controller (simulated): %llu cycles, %llu answers in time, %llu late%s%s\n",
              static_cast<unsigned long long>(st.cycles), static_cast<unsigned long long>(st.answers),
              static_cast<unsigned long long>(st.late_total), st.stopped ? "; stopped: " : "", st.stopped ? st.reason : "");
  return 0;
}

}  // namespace avt::bench
