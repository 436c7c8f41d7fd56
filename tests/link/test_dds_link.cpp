// The DDS link between the two sites, on loopback only (interface "lo", unicast discovery to
// 127.0.0.1): discovery, both directions, the stamps put on the receiver's clock, what a bad
// message gets, a restarted station, and a peer in another process. Every wait is bounded.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <spawn.h>
#include <string>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>

#include <doctest/doctest.h>

#include "avt/base/error.h"
#include "avt/link/dds_link.h"
#include "test_support.h"

extern char** environ;

using namespace avt;
using Clock = std::chrono::steady_clock;

namespace {

// a domain of its own per test process: parallel test runs do not see each other
int TestDomain() { return 10 + static_cast<int>(getpid() % 100); }

link::DdsLinkOptions Options(int domain) {
  link::DdsLinkOptions o;
  o.domain = domain;
  o.interface = "lo";
  o.source = "test.toml";
  o.joint_names = {"joint_a1", "joint_a2", "joint_a3", "joint_a4", "joint_a5", "joint_a6"};
  return o;
}

template <typename F>
bool WaitFor(F done, double seconds) {
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (Clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return done();
}

double Since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

cell::OperatorCommand Command(uint64_t k, double now) {
  cell::OperatorCommand c;
  c.sequence = k;
  c.stamp_s = now;
  c.stylus_read = c.stylus_finite = true;
  c.stylus_stamp_s = now - 0.004;  // the reading is 4 ms old when sent
  c.stylus = {0.5, 0.01 * static_cast<double>(k), 0.3};
  c.deadman = true;
  return c;
}

// Sends commands until the cell takes one (best effort: the first ones may go before discovery).
bool Deliver(link::DdsLink& station, link::DdsLink& cell, uint64_t* k, cell::OperatorCommand* got, Clock::time_point t0,
             const cell::OperatorCommand* proto = nullptr) {
  return WaitFor(
      [&] {
        ++*k;
        cell::OperatorCommand c = proto ? *proto : Command(*k, Since(t0));
        c.sequence = *k;
        station.SendCommand(Since(t0), c);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        return cell.ReceiveCommand(Since(t0), got);
      },
      5.0);
}

}  // namespace

TEST_CASE("dds link: the sites find each other on loopback and the seam's messages cross both ways") {
  const int domain = TestDomain();
  link::DdsLink cell(link::Role::kCell, Options(domain));
  link::DdsLink station(link::Role::kStation, Options(domain));
  CHECK(cell.topic("operator_command") == "rt/avteleop/operator_command");
  REQUIRE(WaitFor([&] { return cell.peer_present() && station.peer_present(); }, 5.0));

  const auto t0 = Clock::now();
  uint64_t k = 0;
  cell::OperatorCommand got;
  REQUIRE(Deliver(station, cell, &k, &got, t0));
  CHECK(got.sequence == k);
  CHECK(got.stylus.y() == doctest::Approx(0.01 * static_cast<double>(k)));
  CHECK(got.deadman);
  CHECK(got.stylus_finite);
  // on the cell's clock (here the same clock): sent just now, the stylus reading 4 ms before
  CHECK(got.stamp_s <= Since(t0));
  CHECK(got.stamp_s > Since(t0) - 0.05);
  CHECK(got.stamp_s - got.stylus_stamp_s == doctest::Approx(0.004).epsilon(1e-6));
  CHECK(station.peer_session() == 0);  // nothing came from the cell yet
  CHECK(cell.peer_session() == station.session());

  // the other way, with the joints
  cell::CellFeedback f;
  f.tool = {{0.5, 0.0, 0.3}, {0.0, 0.01, 0.0}, {0, 0, 0}, 0.0, true};
  f.state = safety::State::kNear;
  f.d = 0.012;
  f.joints = 6;
  f.q = {0.0, -1.57, 1.57, 0.0, 1.57, 0.1, 0.0};
  cell::CellFeedback fb;
  uint64_t n = 0;
  REQUIRE(WaitFor(
      [&] {
        f.sequence = ++n;
        f.stamp_s = f.tool.stamp_s = Since(t0);
        cell.SendFeedback(Since(t0), f);
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        return station.ReceiveFeedback(Since(t0), &fb);
      },
      5.0));
  CHECK(fb.state == safety::State::kNear);
  CHECK(fb.d == 0.012);
  CHECK(fb.tool.p == f.tool.p);
  CHECK(fb.joints == 6);
  CHECK(fb.q[5] == 0.1);
  CHECK(station.peer_session() == cell.session());

  // a stream of 200 commands at 1 kHz: every one that arrives is newer than the last, the newest last
  uint64_t last = got.sequence, taken = 0;
  for (int i = 0; i < 200; ++i) {
    station.SendCommand(Since(t0), Command(++k, Since(t0)));
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
    if (cell.ReceiveCommand(Since(t0), &got)) {
      CHECK(got.sequence > last);
      last = got.sequence;
      ++taken;
    }
  }
  CHECK(WaitFor([&] { return cell.ReceiveCommand(Since(t0), &got) || last == k; }, 1.0));
  if (got.sequence > last) last = got.sequence;
  CHECK(last == k);
  CHECK(taken > 100);  // loopback loses next to nothing; the loop takes one per period
  CHECK(cell.stats().rejected == 0);
  // the sender writes the newest of what the loop queued since it last woke: at most one per send
  CHECK(station.stats().sent > 100);
  CHECK(station.stats().sent <= k);
  CHECK(station.stats().dropped == 0);
}

TEST_CASE("dds link: a command with a bad value is dropped and counted, the ones after it pass") {
  const int domain = TestDomain();
  link::DdsLink cell(link::Role::kCell, Options(domain));
  link::DdsLink station(link::Role::kStation, Options(domain));
  REQUIRE(WaitFor([&] { return cell.peer_present(); }, 5.0));
  const auto t0 = Clock::now();
  uint64_t k = 0;
  cell::OperatorCommand got;
  REQUIRE(Deliver(station, cell, &k, &got, t0));
  // a stylus said finite that is not, and a speed factor out of range
  cell::OperatorCommand bad = Command(++k, Since(t0));
  bad.stylus.x() = std::numeric_limits<double>::quiet_NaN();
  station.SendCommand(Since(t0), bad);
  REQUIRE(WaitFor([&] { return cell.stats().rejected >= 1; }, 2.0));
  CHECK_FALSE(cell.ReceiveCommand(Since(t0), &got));
  CHECK(std::string(cell.last_rejection()).find("stylus") != std::string::npos);
  bad = Command(++k, Since(t0));
  bad.speed_factor = 7.0;
  station.SendCommand(Since(t0), bad);
  REQUIRE(WaitFor([&] { return cell.stats().rejected >= 2; }, 2.0));
  CHECK(std::string(cell.last_rejection()).find("speed_factor") != std::string::npos);
  CHECK_FALSE(cell.ReceiveCommand(Since(t0), &got));
  REQUIRE(Deliver(station, cell, &k, &got, t0));
  CHECK(std::isfinite(got.stylus.x()));
}

TEST_CASE("dds link: a restarted station neither repeats nor undoes an abort") {
  const int domain = TestDomain();
  link::DdsLink cell(link::Role::kCell, Options(domain));
  const auto t0 = Clock::now();
  cell::OperatorCommand got;
  uint64_t first_session = 0;
  {
    link::DdsLink station(link::Role::kStation, Options(domain));
    first_session = station.session();
    cell::OperatorCommand c = Command(0, 0.0);
    c.aborts = 2;
    c.resets = 1;
    uint64_t k = 0;
    REQUIRE(Deliver(station, cell, &k, &got, t0, &c));
    CHECK(got.aborts == 2);
    CHECK(got.resets == 1);
  }
  CHECK(WaitFor([&] { return !cell.peer_present(); }, 5.0));  // the station's writer is gone
  link::DdsLink station(link::Role::kStation, Options(domain));  // starts counting from 0 again
  CHECK(station.session() != first_session);
  cell::OperatorCommand c = Command(0, 0.0);
  uint64_t k = 0;
  REQUIRE(Deliver(station, cell, &k, &got, t0, &c));
  CHECK(cell.peer_session() == station.session());
  CHECK(cell.stats().peer_sessions == 2);
  CHECK(got.aborts == 2);  // no change: no new abort, and none undone
  CHECK(got.resets == 1);
  c.aborts = 1;  // the operator presses abort on the new station
  REQUIRE(Deliver(station, cell, &k, &got, t0, &c));
  CHECK(got.aborts == 3);
}

TEST_CASE("dds link: options DDS cannot use are refused naming the key") {
  auto o = Options(TestDomain());
  o.interface = "eth0\"/><x";
  CHECK_THROWS_AS(link::DdsLink(link::Role::kCell, o), ConfigError);
  o = Options(TestDomain());
  o.domain = 500;
  try {
    link::DdsLink l(link::Role::kCell, o);
    FAIL("accepted domain 500");
  } catch (const ConfigError& e) {
    CHECK(e.field() == "link.domain");
  }
}

TEST_CASE("dds link: a station in another process, through the loopback network") {
  const int domain = TestDomain() + 100;  // not the other tests' domain
  link::DdsLink cell(link::Role::kCell, Options(domain));
  // the station: tests/link/link_station_peer.cpp, a program of its own
  const std::string program = (avt::test::BinaryDir() / "bin/test_link_peer").string();
  std::string domain_arg = std::to_string(domain);
  char* argv[] = {const_cast<char*>(program.c_str()), domain_arg.data(), nullptr};
  pid_t child = 0;
  REQUIRE(posix_spawn(&child, program.c_str(), nullptr, nullptr, argv, environ) == 0);
  const auto t0 = Clock::now();
  // the station echoes the d we send: a round trip through two processes
  cell::CellFeedback f;
  f.tool.valid = true;
  cell::OperatorCommand got;
  bool echoed = false;
  for (uint64_t k = 1; Since(t0) < 6.0 && !echoed; ++k) {
    f.sequence = k;
    f.d = 0.5;
    f.stamp_s = f.tool.stamp_s = Since(t0);
    cell.SendFeedback(Since(t0), f);
    if (cell.ReceiveCommand(Since(t0), &got) && got.stylus.z() == 0.5) echoed = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  CHECK(echoed);
  CHECK(cell.peer_present());
  for (uint64_t k = 1000000; Since(t0) < 7.0; ++k) {  // let it go
    f.sequence = k;
    f.d = 123.0;
    cell.SendFeedback(Since(t0), f);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
    int status = 0;
    if (waitpid(child, &status, WNOHANG) == child) {
      child = 0;
      CHECK(WIFEXITED(status));
      CHECK(WEXITSTATUS(status) == 0);
      break;
    }
  }
  if (child) {
    kill(child, SIGKILL);
    waitpid(child, nullptr, 0);
    FAIL("the station process did not finish");
  }
}

TEST_CASE("dds link: the cameras' cloud crosses quantised to 1 mm, decimated to its budget, whole") {
  const int domain = TestDomain();
  auto cell_options = Options(domain);
  cell_options.cloud_bits_per_s = 8e6;  // at 10 clouds/s: 100 000 bytes, 12 500 points a cloud
  link::DdsLink cell(link::Role::kCell, cell_options);
  link::DdsLink station(link::Role::kStation, Options(domain));
  REQUIRE(WaitFor([&] { return cell.peer_present() && station.peer_present(); }, 5.0));
  // 3 000 points: under the budget and the first cloud's 2 048-point start, then whole
  std::vector<float> xyzd;
  for (int i = 0; i < 3000; ++i) {
    xyzd.insert(xyzd.end(), {0.3f + 0.0001f * static_cast<float>(i), -0.2f, 0.27f + 0.00001f * static_cast<float>(i),
                             0.0123f});
  }
  const auto t0 = Clock::now();
  uint64_t k = 0;
  std::vector<float> got;
  size_t sent = 0;
  bool whole = false;
  for (int attempt = 0; attempt < 30 && !whole; ++attempt) {
    sent = cell.PublishCloud(xyzd.data(), 3000, 10.0);  // takes 80 ms, paced
    // the station reports what it got in its commands: keep them coming
    cell::OperatorCommand c = Command(++k, Since(t0));
    station.SendCommand(Since(t0), c);
    cell::OperatorCommand ignored;
    cell.ReceiveCommand(Since(t0), &ignored);
    if (WaitFor([&] { return station.TakeCloud(&got); }, 1.0)) whole = got.size() == 3000 * 4;
  }
  REQUIRE(whole);
  CHECK(sent == 3000);
  for (size_t i = 0; i < 3000; ++i) {
    for (int a = 0; a < 3; ++a) CHECK(std::abs(got[4 * i + a] - xyzd[4 * i + a]) <= 0.0005f + 1e-6f);
    CHECK(std::abs(got[4 * i + 3] - 0.0123f) <= 0.00005f + 1e-6f);
  }
  // a cloud bigger than the budget is thinned evenly to it
  std::vector<float> big(40000 * 4, 0.5f);
  CHECK(cell.PublishCloud(big.data(), 40000, 10.0) <= 12500);
  CHECK(station.clouds_received() >= 1);
}
