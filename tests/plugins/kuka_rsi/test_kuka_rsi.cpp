// The PC's side of RSI against the controller's (the simulator behind `avteleop-sim rsi`), both
// on loopback in this process, and against a raw socket playing a controller that misbehaves.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstring>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <doctest/doctest.h>

#include "avt/kuka/rsi_client.h"
#include "avt/alloc_counter.h"
#include "avt/kuka/rsi_simulator.h"

using namespace avt::kuka;

namespace {

double g_start = RsiClient::WallNow();
double TestClock(void*) { return RsiClient::WallNow() - g_start; }

void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

// A client on a free port and a simulator sending to it
struct Pair {
  RsiClient client;
  RsiSimulator sim;
  std::atomic<bool> stop{false};
  std::thread thread;
  std::string ended;

  explicit Pair(RsiSimConfig sim_config, RsiClientConfig client_config = {}) {
    std::string error;
    client_config.bind_address = "127.0.0.1";
    client_config.port = 0;
    REQUIRE_MESSAGE(client.Open(client_config, &error), error);
    sim_config.client_port = client.local_port();
    REQUIRE_MESSAGE(sim.Open(sim_config, &error), error);
    client.Start(&TestClock, nullptr);
    thread = std::thread([this] { ended = sim.Run(stop); });
  }
  ~Pair() {
    stop = true;
    thread.join();
    client.Stop();
  }
  // the command to hold where the robot is (rad)
  RsiCommand Hold(const RsiState& s) {
    RsiCommand c;
    std::memcpy(c.q, s.q, sizeof c.q);
    c.stamp_s = TestClock(nullptr);
    return c;
  }
};

// A client without its thread (the test is its network thread, as late as it likes) and a raw
// socket playing the controller
struct Lone {
  RsiClient client;
  avt::plugins::UdpSocket robot;
  sockaddr_in to{};
  char buffer[kMaxTelegramBytes + 1];

  explicit Lone(RsiClientConfig config) {
    config.bind_address = "127.0.0.1";
    config.port = 0;
    config.rt_priority = 0;
    std::string error;
    REQUIRE(client.Open(config, &error));
    client.SetClock(&TestClock, nullptr);
    REQUIRE(robot.Bind("127.0.0.1", 0, &error));
    REQUIRE(avt::plugins::ParseIpv4("127.0.0.1", client.local_port(), &to));
  }
  // a valid state telegram with this IPOC
  void Send(uint64_t ipoc) {
    RobotTelegram t;
    t.ipoc = ipoc;
    t.has_setpoint = true;
    REQUIRE(robot.SendTo(buffer, FormatRobotTelegram(t, buffer, sizeof buffer), to));
  }
};

}  // namespace

TEST_CASE("the robot follows the commands, never faster than the step limit") {
  RsiSimConfig sim;
  RsiClientConfig config;
  for (double& s : config.max_step_deg) s = 0.02;  // 5 deg/s at 4 ms
  Pair pair(sim, config);
  REQUIRE(pair.client.WaitForRobot(2.0));
  RsiState s;
  REQUIRE(pair.client.ReadState(&s));
  CHECK(s.q[1] == doctest::Approx(-M_PI / 2).epsilon(1e-6));  // the simulator's initial A2 -90 deg
  // a step of 5 deg on A1, commanded every 10 ms for 0.5 s
  RsiCommand c = pair.Hold(s);
  c.q[0] += 5.0 * M_PI / 180.0;
  const double t0 = RsiClient::WallNow();
  for (int k = 0; k < 50; ++k) {
    c.stamp_s = TestClock(nullptr);
    pair.client.WriteCommand(c);
    Sleep(0.01);
  }
  RsiSimStatus st;
  REQUIRE(pair.sim.Status(&st));
  INFO("simulator: " << st.reason << ", " << st.cycles << " cycles, " << st.answers << " answers, "
                     << st.late_total << " late");
  CHECK_FALSE(st.stopped);
  CHECK(st.max_correction_step_deg[0] <= 0.02 + 1e-4);  // the answers' corrections: 0.02 deg per cycle at most
  // at the limit all the way: 0.02 deg per 4 ms cycle (the sleeps above last at least 0.5 s)
  const double elapsed = RsiClient::WallNow() - t0;
  CHECK(st.correction_deg[0] == doctest::Approx(std::min(5.0, 0.02 * elapsed / 0.004)).epsilon(0.1));
  CHECK(pair.client.stats().step_limited > 50);
  // then the rest, and the joint follows the command with the joint loop's lag
  for (int k = 0; k < 200; ++k) {
    c.stamp_s = TestClock(nullptr);
    pair.client.WriteCommand(c);
    Sleep(0.01);
  }
  REQUIRE(pair.client.ReadState(&s));
  CHECK(s.q[0] == doctest::Approx(5.0 * M_PI / 180.0).epsilon(1e-3));
  CHECK(pair.client.stats().answers > 500);
  CHECK(pair.client.stats().rejected == 0);
  // the longest gap between two telegrams: at least a cycle (4 ms, the stamps' jitter aside)
  CHECK(pair.client.stats().max_gap_s > 0.003);
}

TEST_CASE("a controller that goes silent is a fault within two cycles; the next telegram starts a new session") {
  RsiSimConfig sim;
  sim.silent_after_s = 0.4;
  Pair pair(sim);
  REQUIRE(pair.client.WaitForRobot(2.0));
  double fault_at = -1.0;
  const double until = RsiClient::WallNow() + 2.0;
  while (RsiClient::WallNow() < until) {
    if (pair.client.Silent(RsiClient::WallNow())) {
      fault_at = RsiClient::WallNow();
      break;
    }
    Sleep(0.0002);
  }
  REQUIRE(fault_at > 0.0);
  RsiState s;
  REQUIRE(pair.client.ReadState(&s));
  // two cycles (8 ms) after the last telegram, measured by the poll above (0.2 ms)
  CHECK(fault_at - s.arrival_wall_s == doctest::Approx(0.008).epsilon(0.15));
  CHECK(s.session == 1);
}

TEST_CASE("a telegram waiting for a late network thread is not the robot's silence; none waiting is") {
  RsiClientConfig config;
  config.rsi_timeout = 25;  // 100 ms
  Lone lone(config);
  RsiClient& client = lone.client;
  auto send = [&](uint64_t ipoc) { lone.Send(ipoc); };
  send(1000);
  REQUIRE(client.ServeOne(0.1));
  CHECK(!client.Silent(RsiClient::WallNow()));
  Sleep(0.004);
  send(1004);   // the robot's next telegram arrives ...
  Sleep(0.012); // ... and the thread is 12 ms late to read it: three cycles
  CHECK(!client.Silent(RsiClient::WallNow()));
  REQUIRE(client.ServeOne(0.1));
  send(1008);  // the thread catches up
  REQUIRE(client.ServeOne(0.1));
  CHECK(!client.Silent(RsiClient::WallNow()));
  Sleep(0.012);  // nothing more from the robot: silent after two cycles
  CHECK(client.Silent(RsiClient::WallNow()));
  // a thread stuck past the controller's Timeout: silence, whatever waits in the socket
  send(1020);
  Sleep(0.11);
  CHECK(client.Silent(RsiClient::WallNow()));
}

TEST_CASE("telegrams of another cycle than configured are found; a lossy link's gaps are not that") {
  // (measured: a plugin told 12 ms on a 4 ms controller reported velocities a third of the true
  // ones, and experiment 1 went 5.8 and 12.4 mm past two of its goals without a word)
  for (const auto& [configured, real] : {std::pair{0.012, 4ull}, std::pair{0.004, 12ull}}) {
    CAPTURE(configured);
    CAPTURE(real);
    RsiClientConfig config;
    config.cycle_s = configured;
    Lone lone(config);
    RsiClient& client = lone.client;
    uint64_t ipoc = 5000;
    auto serve = [&](uint64_t step) {
      ipoc += step;
      lone.Send(ipoc);
      REQUIRE(client.ServeOne(0.1));
    };
    const auto cycle_ms = static_cast<uint64_t>(std::lround(configured * 1e3));
    serve(0);
    // the configured cycle, with telegrams lost now and then (one, two or three in a row): no finding
    for (int k = 0; k < 3 * RsiClient::kOffCycleInARow; ++k) serve(cycle_ms * static_cast<uint64_t>(1 + (k % 4 == 3 ? k % 3 + 1 : 0)));
    CHECK(client.off_cycle_step() == 0);
    CHECK(client.stats().missed > 0);
    // the real cycle: found after kOffCycleInARow telegrams, with the step it has
    for (int k = 0; k < RsiClient::kOffCycleInARow - 1; ++k) serve(real);
    CHECK(client.off_cycle_step() == 0);
    serve(real);
    CHECK(client.off_cycle_step() == real);
  }
}

TEST_CASE("a silence past the controller's timeout ends the session; a short one keeps its corrections") {
  RsiClientConfig config;
  config.bind_address = "127.0.0.1";
  config.port = 0;
  config.rsi_timeout = 25;  // 100 ms
  RsiClient client;
  std::string error;
  REQUIRE(client.Open(config, &error));
  client.Start(&TestClock, nullptr);
  avt::plugins::UdpSocket robot;
  REQUIRE(robot.Bind("127.0.0.1", 0, &error));
  sockaddr_in to;
  REQUIRE(avt::plugins::ParseIpv4("127.0.0.1", client.local_port(), &to));
  char buffer[kMaxTelegramBytes + 1];
  auto exchange = [&](uint64_t ipoc, double a1, SensorTelegram* answer) {
    RobotTelegram t;
    t.ipoc = ipoc;
    t.actual_deg[0] = a1;
    t.has_setpoint = true;
    t.setpoint_deg[0] = a1;
    const size_t n = FormatRobotTelegram(t, buffer, sizeof buffer);
    REQUIRE(robot.SendTo(buffer, n, to));
    sockaddr_in from;
    const long m = robot.Receive(buffer, sizeof buffer, 0.05, &from);
    REQUIRE(m > 0);
    REQUIRE(ParseSensorTelegram(buffer, static_cast<size_t>(m), answer) == TelegramError::kNone);
  };
  SensorTelegram a;
  exchange(1000, 10.0, &a);  // the session starts at A1 = 10 deg
  RsiCommand c;
  c.q[0] = 11.0 * M_PI / 180.0;
  c.stamp_s = TestClock(nullptr);
  client.WriteCommand(c);
  exchange(1004, 10.0, &a);
  exchange(1008, 10.0, &a);
  CHECK(a.correction_deg[0] == doctest::Approx(1.0));  // toward A1 = 11: +1 deg from the start
  Sleep(0.05);  // 12 cycles: a fault for the host, not the end of RSI
  exchange(1060, 10.9, &a);
  CHECK(a.correction_deg[0] == doctest::Approx(1.0));  // the same session, the same correction
  Sleep(0.15);  // past the timeout: RSI has stopped; a new RSI_ON at A1 = 12
  exchange(5000, 12.0, &a);
  CHECK(a.correction_deg[0] == 0.0);
  RsiState s;
  REQUIRE(client.ReadState(&s));
  CHECK(s.session == 2);
  exchange(5004, 12.0, &a);
  CHECK(a.correction_deg[0] == 0.0);  // the command from before the restart is not followed
  client.Stop();
}

TEST_CASE("late answers past the limit: the controller stops the robot, as RSI does") {
  RsiSimConfig sim;
  sim.timeout_count = 10;
  sim.late = 1.0;      // every telegram leaves after the window has closed: no answer can be in time
  sim.late_s = 0.0038;
  Pair pair(sim);
  Sleep(0.5);
  RsiSimStatus st;
  REQUIRE(pair.sim.Status(&st));
  CHECK(st.stopped);
  CHECK(std::string(st.reason) == "RSI stopped: 10 late answers in a row (the ETHERNET object's Timeout 10)");
  CHECK(pair.client.Silent(RsiClient::WallNow()));
  RsiState s;
  REQUIRE(pair.client.ReadState(&s));
  CHECK(s.controller_late == 9);  // the last telegram's Delay: the nine before it
}

TEST_CASE("garbled, truncated, oversized, duplicated, reordered and foreign telegrams are refused and move nothing") {
  RsiClientConfig config;
  config.bind_address = "127.0.0.1";
  config.port = 0;
  config.rt_priority = 0;
  config.robot_address = "127.0.0.1";
  config.silence_cycles = 1000;  // 4 s: the exchanges below wait for answers that do not come
  RsiClient client;
  std::string error;
  REQUIRE(client.Open(config, &error));
  client.Start(&TestClock, nullptr);
  avt::plugins::UdpSocket robot;
  REQUIRE(robot.Bind("127.0.0.1", 0, &error));
  sockaddr_in to;
  REQUIRE(avt::plugins::ParseIpv4("127.0.0.1", client.local_port(), &to));
  auto telegram = [](uint64_t ipoc, double a1) {
    RobotTelegram t;
    t.ipoc = ipoc;
    t.actual_deg[0] = a1;
    char buffer[kMaxTelegramBytes];
    return std::string(buffer, FormatRobotTelegram(t, buffer, sizeof buffer));
  };
  char answer[kMaxTelegramBytes + 1];
  auto exchange = [&](const std::string& datagram) {  // sends; true when an answer came
    REQUIRE(robot.SendTo(datagram.data(), datagram.size(), to));
    sockaddr_in from;
    return robot.Receive(answer, sizeof answer, 0.05, &from) > 0;
  };
  CHECK(exchange(telegram(1000, 10.0)));
  SensorTelegram a;
  REQUIRE(ParseSensorTelegram(answer, std::strlen(answer), &a) == TelegramError::kNone);
  CHECK(a.ipoc == 1000u);

  const std::string good = telegram(1004, 10.0);
  CHECK_FALSE(exchange(good.substr(0, good.size() - 9)));                   // truncated
  CHECK_FALSE(exchange("#" + good.substr(1)));                              // garbled
  CHECK_FALSE(exchange(std::string(3000, '<')));                            // oversized
  CHECK_FALSE(exchange(telegram(1004, 10.0).replace(good.find("10.0000"), 7, "nan")));  // not finite
  CHECK_FALSE(exchange(std::string()));                                     // empty
  CHECK(exchange(telegram(1008, 11.0)));
  CHECK_FALSE(exchange(telegram(1008, 99.0)));                              // duplicate IPOC
  CHECK_FALSE(exchange(telegram(1004, 99.0)));                              // older IPOC
  RsiState s;
  REQUIRE(client.ReadState(&s));
  CHECK(s.q[0] == doctest::Approx(11.0 * M_PI / 180.0));                    // only good telegrams count
  CHECK(s.ipoc == 1008u);

  const RsiStats st = client.stats();
  CHECK(st.telegrams == 2);
  CHECK(st.answers == 2);
  CHECK(st.rejected == 5);
  CHECK(st.rejected_by[static_cast<size_t>(TelegramError::kTooLong)] == 1);
  CHECK(st.rejected_by[static_cast<size_t>(TelegramError::kEmpty)] == 1);
  CHECK(st.rejected_by[static_cast<size_t>(TelegramError::kNotFinite)] == 1);
  CHECK(st.duplicates == 1);
  CHECK(st.out_of_order == 1);
  client.Stop();
}

TEST_CASE("on the wire's faults the simulated controller and the client keep their counts") {
  RsiSimConfig sim;
  sim.drop = 0.02;
  sim.duplicate = 0.02;
  sim.reorder = 0.02;
  sim.garble = 0.02;
  sim.seed = 3;
  Pair pair(sim);
  REQUIRE(pair.client.WaitForRobot(2.0));
  RsiState s;
  REQUIRE(pair.client.ReadState(&s));
  const RsiCommand hold = pair.Hold(s);
  for (int k = 0; k < 150; ++k) {
    RsiCommand c = hold;
    c.stamp_s = TestClock(nullptr);
    pair.client.WriteCommand(c);
    Sleep(0.01);
  }
  const RsiStats st = pair.client.stats();
  RsiSimStatus sst;
  REQUIRE(pair.sim.Status(&sst));
  CHECK(st.rejected > 0);
  CHECK(st.duplicates > 0);
  CHECK(st.out_of_order > 0);
  CHECK(st.missed > 0);
  CHECK_FALSE(sst.stopped);  // a few lost answers in a row never reach the limit
  for (int i = 0; i < kAxes; ++i) CHECK(std::fabs(sst.correction_deg[i]) < 1e-9);  // held: nothing moved
}

TEST_CASE("the network thread's turn (receive, check, answer, publish, prepare) allocates nothing") {
  RsiClientConfig config;
  config.bind_address = "127.0.0.1";
  config.port = 0;
  config.rt_priority = 0;
  RsiClient client;
  std::string error;
  REQUIRE(client.Open(config, &error));
  client.SetClock(&TestClock, nullptr);
  avt::plugins::UdpSocket robot;
  REQUIRE(robot.Bind("127.0.0.1", 0, &error));
  sockaddr_in to;
  REQUIRE(avt::plugins::ParseIpv4("127.0.0.1", client.local_port(), &to));
  std::vector<std::string> telegrams;  // made before counting
  for (int k = 0; k < 200; ++k) {
    RobotTelegram t;
    t.ipoc = 1000 + 4 * static_cast<uint64_t>(k);
    t.actual_deg[0] = 0.01 * k;
    t.has_setpoint = true;
    t.setpoint_deg[0] = 0.01 * k;
    t.late = 0;
    char buffer[kMaxTelegramBytes];
    telegrams.emplace_back(buffer, FormatRobotTelegram(t, buffer, sizeof buffer));
  }
  telegrams.push_back("<Rob><IPOC>nonsense</IPOC></Rob>");
  char answer[kMaxTelegramBytes + 1];
  sockaddr_in from;
  REQUIRE(robot.SendTo(telegrams[0].data(), telegrams[0].size(), to));
  REQUIRE(client.ServeOne(0.1));  // the session's start
  REQUIRE(robot.Receive(answer, sizeof answer, 0.1, &from) > 0);
  RsiCommand c;
  c.q[0] = 0.1;
  size_t answered = 0, allocations = 0;
  {
    avt::test::AllocationCounter counter;
    for (size_t k = 1; k < telegrams.size(); ++k) {
      c.stamp_s = TestClock(nullptr);
      if (k % 3 == 0) client.WriteCommand(c);  // the host's side, too
      robot.SendTo(telegrams[k].data(), telegrams[k].size(), to);
      client.ServeOne(0.1);
      if (robot.Receive(answer, sizeof answer, k + 1 == telegrams.size() ? 0.01 : 0.1, &from) > 0) ++answered;
    }
    allocations = counter.count();
  }
  CHECK(allocations == 0);
  CHECK(answered == telegrams.size() - 2);  // every telegram but the malformed last one
  CHECK(client.stats().rejected == 1);
}
