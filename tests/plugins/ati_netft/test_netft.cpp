// ATI's RDT: records and requests on the wire, and the host's client against the Net F/T
// simulator (`avteleop-sim netft`) on loopback: values, the sensor's rate, faults counted, a
// stopped stream reported and asked for again, the bias command.
#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include <doctest/doctest.h>

#include "avt/ati/netft.h"
#include "avt/ati/rdt.h"
#include "avt/alloc_counter.h"

using namespace avt::ati;

namespace {

double Clock(void*) { return NetFtClient::WallNow(); }
void Sleep(double s) { std::this_thread::sleep_for(std::chrono::duration<double>(s)); }

struct Pair {
  NetFtSimulator sim;
  NetFtClient client;
  std::atomic<bool> stop{false};
  std::thread thread;
  explicit Pair(NetFtSimConfig sim_config, NetFtSimulator::Source source = {}) {
    std::string error;
    sim_config.port = 0;
    REQUIRE_MESSAGE(sim.Open(sim_config, &error), error);
    sim.SetSource(std::move(source));
    NetFtClientConfig c;
    c.sensor_address = "127.0.0.1";
    c.sensor_port = sim.local_port();
    c.bind_address = "127.0.0.1";
    c.counts_per_force = sim_config.counts_per_force;
    c.counts_per_torque = sim_config.counts_per_torque;
    c.restart_s = 0.1;
    REQUIRE_MESSAGE(client.Open(c, &error), error);
    thread = std::thread([this] { sim.Run(stop); });
    client.Start(&Clock, nullptr);
  }
  ~Pair() {
    client.Stop();
    stop = true;
    thread.join();
  }
};

}  // namespace

TEST_CASE("RDT records and requests: big-endian, exact sizes") {
  RdtRecord r;
  r.rdt_sequence = 0x01020304;
  r.ft_sequence = 7;
  r.status = 0x80000000u;
  r.counts[0] = -1;
  r.counts[5] = 123456789;
  uint8_t bytes[kRdtRecordBytes];
  EncodeRecord(r, bytes);
  CHECK(bytes[0] == 0x01);
  CHECK(bytes[3] == 0x04);
  CHECK(bytes[8] == 0x80);
  CHECK(bytes[12] == 0xff);
  RdtRecord back;
  REQUIRE(DecodeRecord(bytes, sizeof bytes, &back));
  CHECK(back.rdt_sequence == r.rdt_sequence);
  CHECK(back.status == r.status);
  CHECK(back.counts[0] == -1);
  CHECK(back.counts[5] == 123456789);
  CHECK_FALSE(DecodeRecord(bytes, 35, &back));
  CHECK_FALSE(DecodeRecord(bytes, 37, &back));
  uint8_t request[kRdtRequestBytes];
  EncodeRequest({static_cast<uint16_t>(RdtCommand::kStartRealTime), 0}, request);
  const uint8_t expected[8] = {0x12, 0x34, 0x00, 0x02, 0, 0, 0, 0};
  for (int i = 0; i < 8; ++i) CHECK(request[i] == expected[i]);
  RdtRequest q;
  REQUIRE(DecodeRequest(request, sizeof request, &q));
  CHECK(q.command == 2);
  request[0] = 0x13;
  CHECK_FALSE(DecodeRequest(request, sizeof request, &q));
}

TEST_CASE("the client reads the simulated sensor's wrench at its rate, in N and N m") {
  NetFtSimConfig config;
  config.rate_hz = 1000.0;
  config.counts_per_force = 1000000.0;
  config.counts_per_torque = 1000.0;
  Pair pair(config, [](double, double w[6]) {
    w[0] = 1.5;
    w[2] = -11.77;
    w[4] = 0.25;
  });
  REQUIRE(pair.client.WaitForData(1.0));
  Sleep(0.5);
  NetFtSample s;
  REQUIRE(pair.client.ReadSample(&s));
  CHECK(s.force[0] == doctest::Approx(1.5));
  CHECK(s.force[2] == doctest::Approx(-11.77));
  CHECK(s.torque[1] == doctest::Approx(0.25));
  CHECK(s.status == 0u);
  const NetFtStats st = pair.client.stats();
  CHECK(st.records > 400);  // 1 kHz for 0.5 s (and a little before)
  CHECK(st.lost == 0);
  CHECK(st.malformed == 0);
  CHECK_FALSE(pair.client.Silent(NetFtClient::WallNow()));
  // the bias command: what it reads now becomes zero
  REQUIRE(pair.client.Bias());
  Sleep(0.05);
  REQUIRE(pair.client.ReadSample(&s));
  CHECK(std::fabs(s.force[2]) < 1e-6);
  CHECK(std::fabs(s.torque[1]) < 1e-6);
}

TEST_CASE("lost, repeated and malformed records are counted; a stopped stream is reported and asked for again") {
  NetFtSimConfig config;
  config.drop = 0.05;
  config.duplicate = 0.05;
  config.reorder = 0.02;
  config.garble = 0.02;
  config.silent_after_s = 0.6;
  Pair pair(config, [](double, double w[6]) { w[2] = 5.0; });
  REQUIRE(pair.client.WaitForData(1.0));
  Sleep(0.4);
  NetFtStats st = pair.client.stats();
  CHECK(st.gaps > 0);
  CHECK(st.lost > 0);
  CHECK(st.repeated > 0);
  CHECK(st.malformed > 0);
  NetFtSample s;
  REQUIRE(pair.client.ReadSample(&s));
  CHECK(s.force[2] == doctest::Approx(5.0));  // a malformed record changed nothing
  // the sensor goes quiet at 0.6 s: silent within its 20 ms, and the client asks again
  Sleep(0.5);
  CHECK(pair.client.Silent(NetFtClient::WallNow()));
  REQUIRE(pair.client.ReadSample(&s));
  CHECK(NetFtClient::WallNow() - s.arrival_wall_s > 0.02);
  st = pair.client.stats();
  CHECK(st.requests >= 3);  // the first, and at least two more every 0.1 s while it is quiet
}

TEST_CASE("a status word other than 0 is kept and counted") {
  NetFtSimConfig config;
  config.status = 0x20000000u;
  Pair pair(config);
  REQUIRE(pair.client.WaitForData(1.0));
  NetFtSample s;
  REQUIRE(pair.client.ReadSample(&s));
  CHECK(s.status == 0x20000000u);
  CHECK(pair.client.stats().bad_status > 0);
}

TEST_CASE("the receiving thread's turn allocates nothing") {
  avt::plugins::UdpSocket sensor;
  std::string error;
  REQUIRE(sensor.Bind("127.0.0.1", 0, &error));
  NetFtClientConfig c;
  c.sensor_address = "127.0.0.1";
  c.sensor_port = sensor.local_port();
  c.bind_address = "127.0.0.1";
  NetFtClient client;
  REQUIRE(client.Open(c, &error));
  client.SetClock(&Clock, nullptr);
  client.Begin();
  char request[16];
  sockaddr_in from;
  REQUIRE(sensor.Receive(request, sizeof request, 0.5, &from) == 8);  // the start request
  uint8_t records[100][kRdtRecordBytes];
  for (int k = 0; k < 100; ++k) {
    RdtRecord r;
    r.rdt_sequence = static_cast<uint32_t>(k + 1 + (k >= 50 ? 3 : 0));  // three lost after the 50th
    r.counts[2] = 1000 * k;
    EncodeRecord(r, records[k]);
  }
  size_t allocations = 0;
  {
    avt::test::AllocationCounter counter;
    for (int k = 0; k < 100; ++k) {
      sensor.SendTo(reinterpret_cast<const char*>(records[k]), kRdtRecordBytes, from);
      client.ServeOne(0.1);
    }
    sensor.SendTo("short", 5, from);
    client.ServeOne(0.1);
    allocations = counter.count();
  }
  CHECK(allocations == 0);
  const NetFtStats st = client.stats();
  CHECK(st.records == 100);
  CHECK(st.lost == 3);
  CHECK(st.malformed == 1);
  NetFtSample s;
  REQUIRE(client.ReadSample(&s));
  CHECK(s.force[2] == doctest::Approx(0.099));
  CHECK(s.sequence == 103u);
}

TEST_CASE("records waiting for a late receiving thread are not a stopped stream; none waiting is") {
  avt::plugins::UdpSocket sensor;
  std::string error;
  REQUIRE(sensor.Bind("127.0.0.1", 0, &error));
  NetFtClientConfig c;
  c.sensor_address = "127.0.0.1";
  c.sensor_port = sensor.local_port();
  c.bind_address = "127.0.0.1";
  c.silence_s = 0.02;
  c.restart_s = 0.2;
  NetFtClient client;
  REQUIRE(client.Open(c, &error));
  client.SetClock(&Clock, nullptr);  // no thread: this test is the receiving thread, and late
  client.Begin();
  char request[16];
  sockaddr_in from;
  REQUIRE(sensor.Receive(request, sizeof request, 0.5, &from) == 8);
  uint32_t sequence = 0;
  auto send = [&] {
    RdtRecord r;
    r.rdt_sequence = ++sequence;
    uint8_t bytes[kRdtRecordBytes];
    EncodeRecord(r, bytes);
    REQUIRE(sensor.SendTo(reinterpret_cast<const char*>(bytes), kRdtRecordBytes, from));
  };
  send();
  client.ServeOne(0.1);
  CHECK_FALSE(client.Silent(NetFtClient::WallNow()));
  Sleep(0.001);
  send();        // the next record arrives ...
  Sleep(0.03);   // ... and the thread is 30 ms late to read it
  CHECK_FALSE(client.Silent(NetFtClient::WallNow()));
  client.ServeOne(0.1);
  // the longest silence is the sensor's, on the kernel's stamps: 1 ms, not the thread's 30
  CHECK(client.stats().max_silence_s < 0.02);
  send();
  client.ServeOne(0.1);
  CHECK_FALSE(client.Silent(NetFtClient::WallNow()));
  Sleep(0.03);  // nothing more from the sensor
  CHECK(client.Silent(NetFtClient::WallNow()));
  send();  // a thread stuck past the restart time: silence, whatever waits
  Sleep(0.25);
  CHECK(client.Silent(NetFtClient::WallNow()));
  // read at last: the sensor was quiet the 30 ms before this record, not the 250 ms after it
  client.ServeOne(0.1);
  const double silence = client.stats().max_silence_s;
  CHECK(silence >= 0.029);
  CHECK(silence < 0.2);
}
