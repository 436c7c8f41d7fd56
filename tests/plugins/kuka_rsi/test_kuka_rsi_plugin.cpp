// org.avteleop.kuka.rsi and org.avteleop.ati.netft through the plugin host, against their
// simulators: what the host reads, the fault when the device goes quiet, and each refusal with a
// message that says what to check.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include <doctest/doctest.h>

#include "avt/abi/ext/robot.h"
#include "avt/abi/ext/wrench.h"
#include "avt/ati/netft.h"
#include "avt/base/error.h"
#include "avt/config/document.h"
#include "avt/kuka/rsi_simulator.h"
#include "avt/plugin_host/plugin_instance.h"
#include "avt/plugin_host/plugin_library.h"
#include "test_support.h"

using namespace avt;

namespace {

void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

std::string Urdf() { return (avt::test::SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf").string(); }

struct Loaded {
  plugin_host::HostClock clock;
  std::string log;
  std::unique_ptr<plugin_host::PluginInstance> instance;
};

// Loads `id` from `file` with `params` on a wall clock (or a simulated one); throws what Create does
std::unique_ptr<Loaded> Load(const char* file, const char* id, const std::string& params, bool simulated = false) {
  auto loaded = std::make_unique<Loaded>();
  loaded->clock.SetSimulated(simulated);
  const auto doc = config::Document::ParseString(params, "params.toml", avt::test::SourceDir() / "assets/cells");
  auto lib = std::shared_ptr<plugin_host::PluginLibrary>(
      plugin_host::PluginLibrary::Open(avt::test::BinaryDir() / "lib/avteleop/plugins" / file));
  Loaded* raw = loaded.get();
  loaded->instance = plugin_host::PluginInstance::Create(
      lib, id, "dev", doc->AsOpaqueTable(), &loaded->clock,
      [raw](avt_log_severity_t, const std::string& source, const std::string& m) { raw->log += source + ": " + m + "\n"; });
  return loaded;
}

std::string RsiParams(uint16_t port, const std::string& extra = "") {
  char text[1024];
  std::snprintf(text, sizeof text,
                "urdf = \"%s\"\nbase_link = \"base_link\"\ntip_link = \"polisher_tcp\"\nbind = \"127.0.0.1\"\nport = %u\n"
                "robot_address = \"127.0.0.1\"\nconnect_timeout = 0.5\n%s",
                Urdf().c_str(), static_cast<unsigned>(port), extra.c_str());
  return text;
}

// a free UDP port on loopback (bound and released)
uint16_t FreePort() {
  plugins::UdpSocket s;
  std::string error;
  REQUIRE(s.Bind("127.0.0.1", 0, &error));
  return s.local_port();
}

}  // namespace

TEST_CASE("kuka.rsi: the robot's state through the host, and a fault within two cycles when it goes quiet") {
  const uint16_t port = FreePort();
  auto rsi = Load("avt_kuka_rsi.so", "org.avteleop.kuka.rsi", RsiParams(port));
  const auto* robot =
      static_cast<const avt_plugin_robot_t*>(rsi->instance->plugin()->get_extension(rsi->instance->plugin(), AVT_EXT_ROBOT));
  REQUIRE(robot);
  CHECK(robot->joint_count(rsi->instance->plugin()) == 6);
  kuka::RsiSimConfig sc;
  sc.client_port = port;
  sc.silent_after_s = 1.0;
  kuka::RsiSimulator sim;
  std::string error;
  REQUIRE(sim.Open(sc, &error));
  std::atomic<bool> stop{false};
  std::thread thread([&] { sim.Run(stop); });
  rsi->instance->Activate(0.01);
  avt_joint_state_t state{};
  state.struct_size = sizeof state;
  REQUIRE(robot->read_state(rsi->instance->plugin(), &state) == AVT_OK);
  CHECK((state.flags & AVT_ROBOT_STATE_VALID) != 0u);
  CHECK(state.q[2] == doctest::Approx(M_PI / 2).epsilon(1e-5));
  // a command outside the URDF's limits is refused; one inside is taken
  avt_joint_command_t command{};
  command.struct_size = sizeof command;
  command.joint_count = 6;
  for (int i = 0; i < 6; ++i) command.q_c[i] = state.q[i];
  command.q_c[0] = 10.0;
  CHECK(robot->write_command(rsi->instance->plugin(), &command) == AVT_ERROR_LIMIT);
  command.q_c[0] = NAN;
  CHECK(robot->write_command(rsi->instance->plugin(), &command) == AVT_ERROR_NOT_FINITE);
  command.q_c[0] = state.q[0] + 0.01;
  CHECK(robot->write_command(rsi->instance->plugin(), &command) == AVT_OK);
  // the controller goes quiet at 1 s: FAULT, and the host's update says why
  Sleep(1.1);
  REQUIRE(robot->read_state(rsi->instance->plugin(), &state) == AVT_OK);
  CHECK((state.flags & AVT_ROBOT_STATE_FAULT) != 0u);
  CHECK((state.flags & AVT_ROBOT_STATE_VALID) == 0u);
  avt_update_context_t context{sizeof(avt_update_context_t), 0, 0, 0.0, 0.01};
  CHECK(rsi->instance->Update(context));
  rsi->instance->host().DrainLog();
  CHECK(rsi->log.find("the robot controller stopped sending RSI telegrams") != std::string::npos);
  rsi->instance->Deactivate();
  rsi->instance->host().DrainLog();
  CHECK(rsi->log.find("0 rejected") != std::string::npos);
  stop = true;
  thread.join();
  kuka::RsiSimStatus st;
  REQUIRE(sim.Status(&st));
  CHECK(st.correction_deg[0] == doctest::Approx(0.573).epsilon(0.01));  // the 0.01 rad it was sent
}

TEST_CASE("kuka.rsi: refusals that say what to check") {
  const uint16_t port = FreePort();
  // no controller: activation fails after connect_timeout, naming the port and RSI_ON
  {
    auto rsi = Load("avt_kuka_rsi.so", "org.avteleop.kuka.rsi", RsiParams(port));
    CHECK_THROWS_WITH_AS(rsi->instance->Activate(0.01), doctest::Contains("activate"), ConfigError);
    rsi->instance->host().DrainLog();
    CHECK(rsi->log.find("no RSI telegram on udp 127.0.0.1:" + std::to_string(port) + " within 0.5 s") != std::string::npos);
    CHECK(rsi->log.find("RSI_ON") != std::string::npos);
  }
  // simulated time: a real robot cannot run in it
  {
    auto rsi = Load("avt_kuka_rsi.so", "org.avteleop.kuka.rsi", RsiParams(port), true);
    CHECK_THROWS_AS(rsi->instance->Activate(0.01), ConfigError);
    rsi->instance->host().DrainLog();
    CHECK(rsi->log.find("needs the wall clock") != std::string::npos);
  }
  auto refused = [&](const std::string& extra, const char* key) {
    INFO(extra);
    try {
      Load("avt_kuka_rsi.so", "org.avteleop.kuka.rsi", RsiParams(port, extra));
      FAIL("accepted");
    } catch (const ConfigError& e) {
      CHECK(std::string(e.what()).find(key) != std::string::npos);
    }
  };
  refused("cycle = 0.005\n", "cycle");
  refused("joint_sign = [1, 1, 2, 1, 1, 1]\n", "joint_sign");
  refused("max_step = [1, 1, 1]\n", "max_step");
  refused("correction_lower = [1, 0, 0, 0, 0, 0]\n", "correction_lower");
  refused("rsi_timeout = 0\n", "rsi_timeout");
  refused("sen_type = \"a\\\"b\"\n", "port");  // what Open refuses is reported against its key
  // the port taken by another socket
  plugins::UdpSocket other;
  std::string error;
  REQUIRE(other.Bind("127.0.0.1", 0, &error));
  try {
    Load("avt_kuka_rsi.so", "org.avteleop.kuka.rsi", RsiParams(other.local_port()));
    FAIL("accepted");
  } catch (const ConfigError& e) {
    CHECK(std::string(e.what()).find("cannot bind udp 127.0.0.1:" + std::to_string(other.local_port())) != std::string::npos);
  }
}

TEST_CASE("ati.netft: the wrench through the host; a stopped stream is not valid and is reported") {
  ati::NetFtSimConfig sc;
  sc.port = 0;
  sc.silent_after_s = 0.8;
  ati::NetFtSimulator sim;
  std::string error;
  REQUIRE(sim.Open(sc, &error));
  sim.SetSource([](double, double w[6]) { w[2] = -11.77; });
  std::atomic<bool> stop{false};
  std::thread thread([&] { sim.Run(stop); });
  char params[256];
  std::snprintf(params, sizeof params, "address = \"127.0.0.1\"\nport = %u\nbind = \"127.0.0.1\"\n",
                static_cast<unsigned>(sim.local_port()));
  auto ft = Load("avt_ati_netft.so", "org.avteleop.ati.netft", params);
  const auto* wrench =
      static_cast<const avt_plugin_wrench_t*>(ft->instance->plugin()->get_extension(ft->instance->plugin(), AVT_EXT_WRENCH));
  REQUIRE(wrench);
  ft->instance->Activate(0.01);
  Sleep(0.1);
  avt_wrench_sample_t sample{};
  sample.struct_size = sizeof sample;
  REQUIRE(wrench->read(ft->instance->plugin(), &sample) == AVT_OK);
  CHECK((sample.flags & AVT_WRENCH_VALID) != 0u);
  CHECK(sample.force[2] == doctest::Approx(-11.77));
  const uint64_t sequence = sample.sequence;
  Sleep(0.05);
  REQUIRE(wrench->read(ft->instance->plugin(), &sample) == AVT_OK);
  CHECK(sample.sequence > sequence + 30);  // 1 kHz
  Sleep(0.8);
  REQUIRE(wrench->read(ft->instance->plugin(), &sample) == AVT_OK);
  CHECK((sample.flags & AVT_WRENCH_VALID) == 0u);
  avt_update_context_t context{sizeof(avt_update_context_t), 0, 0, 0.0, 0.01};
  CHECK(ft->instance->Update(context));
  ft->instance->host().DrainLog();
  CHECK(ft->log.find("the Net F/T stopped streaming") != std::string::npos);
  ft->instance->Deactivate();
  stop = true;
  thread.join();
  // no sensor: activation fails naming the address
  std::snprintf(params, sizeof params, "address = \"127.0.0.1\"\nport = %u\nbind = \"127.0.0.1\"\nconnect_timeout = 0.3\n",
                static_cast<unsigned>(FreePort()));
  auto none = Load("avt_ati_netft.so", "org.avteleop.ati.netft", params);
  CHECK_THROWS_AS(none->instance->Activate(0.01), ConfigError);
  none->instance->host().DrainLog();
  CHECK(none->log.find("no RDT record from 127.0.0.1:") != std::string::npos);
  CHECK_THROWS_WITH_AS(Load("avt_ati_netft.so", "org.avteleop.ati.netft", "address = \"sensor.local\"\n"),
                       doctest::Contains("address"), ConfigError);
}
