// The two programs, `avteleop cell` and `avteleop station`, in network namespaces this test makes
// (root): the cell in one, the station in another, joined through a third by avt-wire — a
// user-space cable that delays, jitters, reorders and drops Ethernet frames (the kernel has no
// netem). Addresses 10.77.0.1 (cell) and 10.77.0.2 (station) exist only inside those namespaces.
// Every wait is bounded; the namespaces are removed whatever happens.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <doctest/doctest.h>

#include "avt/record/recording.h"
#include "avt/render/image.h"
#include "avt/safety/supervisor.h"
#include "processes.h"
#include "test_support.h"

extern char** environ;

namespace {

using namespace avt::test::processes;

// Three namespaces: cell <-> wire <-> station.
class Namespaces {
 public:
  Namespaces() : id_(std::to_string(getpid() % 100000)), cell_("avtc" + id_), station_("avts" + id_), wire_("avtw" + id_) {
    if (geteuid() != 0) return;
    const std::string q = " >/dev/null 2>&1";
    ok_ = Shell("ip netns add " + cell_ + q) == 0 && Shell("ip netns add " + station_ + q) == 0 &&
          Shell("ip netns add " + wire_ + q) == 0 &&
          Shell("ip link add vc netns " + cell_ + " type veth peer name wc netns " + wire_ + q) == 0 &&
          Shell("ip link add vs netns " + station_ + " type veth peer name ws netns " + wire_ + q) == 0 &&
          Shell("ip -n " + cell_ + " addr add 10.77.0.1/24 dev vc" + q) == 0 &&
          Shell("ip -n " + station_ + " addr add 10.77.0.2/24 dev vs" + q) == 0;
    for (const auto& [ns, dev] : {std::pair{cell_, "vc"}, {station_, "vs"}, {wire_, "wc"}, {wire_, "ws"}}) {
      ok_ = ok_ && Shell("ip -n " + ns + " link set " + dev + " up" + q) == 0 && Shell("ip -n " + ns + " link set lo up" + q) == 0;
    }
  }
  ~Namespaces() {
    for (const auto& ns : {cell_, station_, wire_}) Shell("ip netns del " + ns + " >/dev/null 2>&1");
  }
  bool ok() const { return ok_; }
  std::vector<std::string> In(const std::string& ns, std::vector<std::string> args) const {
    args.insert(args.begin(), {"/usr/sbin/ip", "netns", "exec", ns});
    return args;
  }
  const std::string& cell() const { return cell_; }
  const std::string& station() const { return station_; }
  const std::string& wire() const { return wire_; }

 private:
  std::string id_, cell_, station_, wire_;
  bool ok_ = false;
};

std::vector<std::string> Wire(const Namespaces& ns, double delay, double jitter, double loss, double seconds) {
  return ns.In(ns.wire(), {Bin("avt-wire"), "--a", "wc", "--b", "ws", "--delay", std::to_string(delay), "--jitter",
                           std::to_string(jitter), "--loss", std::to_string(loss), "--seed", "7", "--duration",
                           std::to_string(seconds)});
}

// The cable, started before the sites (their first discovery messages go through it).
std::unique_ptr<Process> StartWire(const Namespaces& ns, double delay, double jitter, double loss,
                                   const std::filesystem::path& out) {
  auto wire = std::make_unique<Process>(Wire(ns, delay, jitter, loss, 150.0), out);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return wire;
}

std::vector<std::string> CellSite(const Namespaces& ns, const std::string& scenario, double duration,
                                  const std::filesystem::path& log) {
  return ns.In(ns.cell(), {Bin("avteleop"), "cell", "--scenario", scenario, "--duration", std::to_string(duration),
                           "--wait", "20", "--interface", "vc", "--domain", "7", "--security", "off", "--log", log.string()});
}

std::vector<std::string> StationSite(const Namespaces& ns, const std::string& scenario, double duration,
                                     const std::filesystem::path& record = {}) {
  std::vector<std::string> args = {Bin("avteleop"), "station", "--scenario", scenario, "--duration",
                                   std::to_string(duration), "--wait", "20", "--interface", "vs", "--domain", "7",
                                   "--security", "off"};
  if (!record.empty()) args.insert(args.end(), {"--record", record.string()});
  return ns.In(ns.station(), args);
}

#define REQUIRE_NAMESPACES(ns)                                                           \
  if (!(ns).ok()) {                                                                      \
    if (geteuid() != 0) {                                                                \
      MESSAGE("skipped: network namespaces need root (ip netns); run the suite as root"); \
      return;                                                                            \
    }                                                                                    \
    FAIL("could not make the test's network namespaces (ip netns, veth)");               \
  }

// After the link went away mid-motion: the cell's log shows the stop within the link's timeout of
// the last new command, and no motion and no engagement after it.
void CheckStoppedAfterLoss(const std::vector<avt::test::CsvRow>& rows, double timeout_s) {
  double last_new = -1.0, stop = -1.0;
  size_t stop_row = 0;
  std::string previous;
  bool engaged = false;
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const std::string stylus = r["stylus_x"] + r["stylus_y"] + r["stylus_z"];
    if (r["indicator"] == "engaged") engaged = true;
    if (engaged && stop < 0.0) {
      if (stylus != previous) last_new = r.Number("t");
      if (r["indicator"] == "stopped") {
        stop = r.Number("t");
        stop_row = i;
      }
    }
    previous = stylus;
  }
  REQUIRE(engaged);
  REQUIRE(stop > 0.0);
  MESSAGE("last new command at " << last_new << " s, stopped at " << stop << " s");
  CHECK(stop - last_new <= timeout_s + 0.02);  // the rows are 10 ms apart
  // stopped for good: the operator never re-armed (the script holds the deadman), and the tool
  // comes to rest within a second and stays there
  double x0 = 0, y0 = 0, z0 = 0;
  bool have_rest = false;
  for (size_t i = stop_row; i < rows.size(); ++i) {
    const auto& r = rows[i];
    CHECK_MESSAGE(r["indicator"] != "engaged", "engaged again at " << r["t"] << " s");
    if (r.Number("t") < stop + 1.0) continue;
    if (!have_rest) {
      x0 = r.Number("x");
      y0 = r.Number("y");
      z0 = r.Number("z");
      have_rest = true;
    }
    const double moved = std::sqrt(std::pow(r.Number("x") - x0, 2) + std::pow(r.Number("y") - y0, 2) +
                                   std::pow(r.Number("z") - z0, 2));
    CHECK_MESSAGE(moved < 1e-4, "moved " << moved << " m at " << r["t"] << " s");
    if (moved >= 1e-4) break;
  }
  CHECK(have_rest);
}

}  // namespace

TEST_CASE("two sites: experiment 1 as two programs on one machine gives the one-process figures") {
  const auto dir = avt::test::ScratchDir("sites_experiment1_lo");
  const std::string scenario = Scenario("experiment1_three_points");
  const std::string domain = std::to_string(150 + getpid() % 50);
  Process cell({Bin("avteleop"), "cell", "--scenario", scenario, "--wait", "20", "--domain", domain, "--log",
                (dir / "cell.csv").string()},
               dir / "cell.out");
  Process station({Bin("avteleop"), "station", "--scenario", scenario, "--wait", "20", "--domain", domain},
                  dir / "station.out");
  const int cell_status = cell.Wait(140.0);
  const int station_status = station.Wait(20.0);
  INFO("cell:\n" << cell.Output() << "\nstation:\n" << station.Output());
  REQUIRE(cell_status == 0);
  CHECK(station_status == 0);
  const Experiment1Figures two = Figures(avt::test::ReadCsvLog(dir / "cell.csv"));
  const Experiment1Figures one = OneProcess(dir, scenario);
  Print("two programs (loopback)", two);
  Print("one process", one);
  // the same run within the wall clock's jitter: the station's script and the cell's loop are
  // paced by two clocks on a 2-core machine (alone: within 0.01 mm and 0.5 % of contact time;
  // beside a busy process up to 0.6 mm at a goal and ~5 % less contact)
  for (int g = 0; g < 3; ++g) CHECK(std::abs(two.closest[g] - one.closest[g]) < 0.001);
  CHECK(std::abs(two.min_d - one.min_d) < 0.0002);
  CHECK(std::abs(two.contact - one.contact) < 0.1 * one.contact);
  CHECK(std::abs(two.mean_force - one.mean_force) < 0.3);
  CHECK(std::abs(two.max_force - one.max_force) < 0.5);
}

TEST_CASE("two sites: experiment 1 over 20 ms +- 5 ms and 1 % loss reaches its goals, never closer than eps_d") {
  Namespaces ns;
  REQUIRE_NAMESPACES(ns);
  const auto dir = avt::test::ScratchDir("sites_experiment1");
  const std::string scenario = Scenario("experiment1_three_points");
  const auto wire = StartWire(ns, 0.020, 0.005, 0.01, dir / "wire.out");
  Process cell(CellSite(ns, scenario, 95.0, dir / "cell.csv"), dir / "cell.out");
  Process station(StationSite(ns, scenario, 95.0), dir / "station.out");
  const int cell_status = cell.Wait(140.0);
  const int station_status = station.Wait(20.0);
  wire->Kill(SIGTERM);
  INFO("cell:\n" << cell.Output() << "\nstation:\n" << station.Output());
  REQUIRE(cell_status == 0);
  CHECK(station_status == 0);
  const Experiment1Figures two = Figures(avt::test::ReadCsvLog(dir / "cell.csv"));
  const Experiment1Figures one = OneProcess(dir, scenario);
  Print("two programs, 20 +- 5 ms, 1 % loss", two);
  Print("one process", one);
  // 40 ms round trip: the operator feels the tool later (Eq. (10) on delayed feedback) and the
  // treatment is a little shorter; the goals and the safety are the same
  for (int g = 0; g < 3; ++g) {
    CHECK(two.closest[g] < 0.003);  // eps_d = 2 mm above each goal, within 1 mm
    CHECK(std::abs(two.closest[g] - one.closest[g]) < 0.001);
  }
  CHECK(two.min_d > 0.002 - 1e-4);  // never closer than eps_d
  CHECK(two.contact > 0.7 * one.contact);
  CHECK(std::abs(two.mean_force - one.mean_force) < 0.5);
  CHECK(two.max_force < 17.0);
  CHECK(cell.Output().find("0 rejected") != std::string::npos);
}

TEST_CASE("two sites: the link cut mid-motion stops the robot within the link's timeout, for good") {
  Namespaces ns;
  REQUIRE_NAMESPACES(ns);
  const auto dir = avt::test::ScratchDir("sites_cut");
  const std::string scenario = Scenario("experiment1_three_points");
  auto wire = StartWire(ns, 0.002, 0.0, 0.0, dir / "wire1.out");
  Process cell(CellSite(ns, scenario, 12.0, dir / "cell.csv"), dir / "cell.out");
  Process station(StationSite(ns, scenario, 12.0), dir / "station.out");
  REQUIRE(cell.WaitFor("near -> engaged", 25.0));
  std::this_thread::sleep_for(std::chrono::seconds(2));  // moving towards the first goal
  wire.reset();  // the cable is pulled (the wire process killed)
  std::this_thread::sleep_for(std::chrono::seconds(2));
  Process wire2(Wire(ns, 0.002, 0.0, 0.0, 60.0), dir / "wire2.out");  // and plugged in again
  const int cell_status = cell.Wait(30.0);
  station.Wait(10.0);
  INFO("cell:\n" << cell.Output() << "\nstation:\n" << station.Output());
  REQUIRE(cell_status == 0);
  CHECK(cell.Output().find("watchdog: operator_link late") != std::string::npos);
  CheckStoppedAfterLoss(avt::test::ReadCsvLog(dir / "cell.csv"), 0.05);
  CHECK(station.Output().find("the robot cell is silent") != std::string::npos);
}

TEST_CASE("two sites: the station killed mid-motion stops the robot within the link's timeout, for good") {
  Namespaces ns;
  REQUIRE_NAMESPACES(ns);
  const auto dir = avt::test::ScratchDir("sites_station_killed");
  const std::string scenario = Scenario("experiment1_three_points");
  const auto wire = StartWire(ns, 0.002, 0.0, 0.0, dir / "wire.out");
  Process cell(CellSite(ns, scenario, 10.0, dir / "cell.csv"), dir / "cell.out");
  Process station(StationSite(ns, scenario, 30.0), dir / "station.out");
  REQUIRE(cell.WaitFor("near -> engaged", 25.0));
  std::this_thread::sleep_for(std::chrono::seconds(2));
  station.Kill(SIGKILL);
  CHECK(station.Wait(5.0) == 128 + SIGKILL);
  const int cell_status = cell.Wait(30.0);
  INFO("cell:\n" << cell.Output());
  REQUIRE(cell_status == 0);
  CheckStoppedAfterLoss(avt::test::ReadCsvLog(dir / "cell.csv"), 0.05);
}

TEST_CASE("two sites: a restarted cell is announced at the station, which anchors again and drives it") {
  Namespaces ns;
  REQUIRE_NAMESPACES(ns);
  const auto dir = avt::test::ScratchDir("sites_cell_restart");
  const std::string scenario = Scenario("experiment1_three_points");
  const auto wire = StartWire(ns, 0.002, 0.0, 0.0, dir / "wire.out");
  Process station(StationSite(ns, scenario, 25.0, dir / "station.mcap"), dir / "station.out");
  {
    Process cell(CellSite(ns, scenario, 30.0, dir / "cell1.csv"), dir / "cell1.out");
    REQUIRE(cell.WaitFor("near -> engaged", 25.0));
    std::this_thread::sleep_for(std::chrono::seconds(1));
    cell.Kill(SIGKILL);  // the robot's PC loses power
    CHECK(cell.Wait(5.0) == 128 + SIGKILL);
  }
  REQUIRE(station.WaitFor("the robot cell is silent", 5.0));
  Process cell(CellSite(ns, scenario, 5.0, dir / "cell2.csv"), dir / "cell2.out");
  const int cell_status = cell.Wait(30.0);
  INFO("cell 2:\n" << cell.Output() << "\nstation:\n" << station.Output());
  REQUIRE(cell_status == 0);
  CHECK(station.WaitFor("the robot cell restarted", 5.0));
  // the new cell took the station's commands; it does not engage on a deadman held through the
  // restart (the operator must release and press it again)
  const auto rows = avt::test::ReadCsvLog(dir / "cell2.csv");
  REQUIRE(!rows.empty());
  bool commanded = false;
  for (const auto& r : rows) {
    commanded = commanded || !r["stylus_x"].empty();
    CHECK(r["indicator"] != "engaged");
  }
  CHECK(commanded);
  station.Kill(SIGTERM);
  CHECK(station.Wait(10.0) == 128 + SIGTERM);
  // the station's recording (closed whole on SIGTERM): both cells' statuses as it took them, the
  // operator's deadman and haptic force beside them, and what it announced
  avt::record::Recording rec;
  std::string error;
  REQUIRE_MESSAGE(avt::record::LoadRecording(dir / "station.mcap", &rec, &error), error);
  CHECK(rec.note.empty());
  MESSAGE("the station's recording: " << rec.periods.size() << " statuses over " << rec.end() - rec.start() << " s, "
                                      << rec.events.size() << " events");
  CHECK(rec.periods.size() > 500);
  bool engaged = false, deadman = false, haptic = false;
  for (const auto& p : rec.periods) {
    engaged = engaged || p.indicator == avt::safety::State::kEngaged;
    deadman = deadman || p.deadman;
    haptic = haptic || (p.has_haptic_force && std::abs(p.haptic_force[2]) + std::abs(p.haptic_force[0]) > 0.0);
    CHECK(std::string(p.state).rfind("station:", 0) == 0);
  }
  CHECK(engaged);  // the first cell, driven
  CHECK(deadman);
  CHECK(haptic);
  auto said = [&](const std::string& text) {
    for (const auto& e : rec.events) {
      if (e.text.find(text) != std::string::npos) return true;
    }
    return false;
  };
  CHECK(said("the robot cell is silent"));
  CHECK(said("the robot cell restarted"));
}

TEST_CASE("two sites: the desktop GUI as the station drives the cell, and shows it from its status") {
  // on one machine (loopback), the GUI under a virtual X server with scripted key presses
  const auto dir = avt::test::ScratchDir("sites_gui_station");
  const std::string domain = std::to_string(150 + getpid() % 50);
  const std::string cell_file = (avt::test::SourceDir() / "assets/cells/teleoperation.toml").string();
  Process cell({Bin("avteleop"), "cell", "--cell", cell_file, "--duration", "9", "--wait", "20", "--domain", domain,
                "--log", (dir / "cell.csv").string()},
               dir / "cell.out");
  const auto png = dir / "shot.png";
  // the deadman at 1 s, forward (w) from 2 s to 4 s
  Process gui({"/usr/bin/xvfb-run", "-a", "-s", "-screen 0 1280x800x24", Bin("avteleop"), "gui", "--station",
               "--domain", domain, "--duration", "7", "--points", "20000", "--inject", "1:space,2:w,4:w:up",
               "--screenshot", png.string(), "--record", (dir / "station.mcap").string()},
              dir / "gui.out");
  const int gui_status = gui.Wait(60.0);
  const int cell_status = cell.Wait(30.0);
  INFO("gui:\n" << gui.Output() << "\ncell:\n" << cell.Output());
  REQUIRE(gui_status == 0);
  REQUIRE(cell_status == 0);
  CHECK(gui.Output().find("state at the end: engaged") != std::string::npos);
  // the robot moved where the keys said: forward is +x in the base frame, the hand at 5 cm/s for ~2 s
  const auto rows = avt::test::ReadCsvLog(dir / "cell.csv");
  REQUIRE(rows.size() > 100);
  double x_engaged = 0.0, x_max = -1e9;
  bool engaged = false;
  for (const auto& r : rows) {
    if (!engaged && r["indicator"] == "engaged") {
      engaged = true;
      x_engaged = r.Number("x");
    }
    if (engaged) x_max = std::max(x_max, r.Number("x"));
  }
  REQUIRE(engaged);
  MESSAGE("the tool went " << (x_max - x_engaged) * 1e3 << " mm forward");
  CHECK(x_max - x_engaged > 0.03);
  CHECK(x_max - x_engaged < 0.15);
  // the screenshot: the state indicator's engaged colour on the tool, drawn from the cell's status
  REQUIRE(std::filesystem::exists(png));
  const avt::render::Image shot = avt::render::ReadPng(png);
  const avt::safety::Rgb engaged_colour = avt::safety::StateColor(avt::safety::State::kEngaged);
  const avt::safety::Rgb near_colour = avt::safety::StateColor(avt::safety::State::kNear);
  int engaged_pixels = 0, near_pixels = 0;
  for (int y = 0; y < shot.height; ++y) {
    for (int x = 0; x < shot.width; ++x) {
      const uint8_t* p = shot.At(x, y);
      engaged_pixels += p[0] == engaged_colour.r && p[1] == engaged_colour.g && p[2] == engaged_colour.b;
      near_pixels += p[0] == near_colour.r && p[1] == near_colour.g && p[2] == near_colour.b;
    }
  }
  MESSAGE(engaged_pixels << " pixels of the engaged colour, " << near_pixels << " of the near colour");
  CHECK(engaged_pixels > 200);
  CHECK(near_pixels == 0);
}

namespace {

// "p50 X ms, p99 Y ms" after `key` in `output`: Y (ms); -1 when absent.
double P99AfterMs(const std::string& output, const std::string& key) {
  const auto at = output.find(key);
  if (at == std::string::npos) return -1.0;
  const auto p99 = output.find("p99 ", at);
  return p99 == std::string::npos ? -1.0 : std::stod(output.substr(p99 + 4));
}

}  // namespace

TEST_CASE("two sites: the cameras' cloud on a slow link thins out to fit, and the state is not behind it") {
  Namespaces ns;
  REQUIRE_NAMESPACES(ns);
  const auto dir = avt::test::ScratchDir("sites_cloud_cap");
  // the vision cell (four simulated Kinects: ~11 000 checked points a cloud at ~2.5 clouds/s, ~4.5
  // Mbit/s paced — whole on a 20 Mbit/s link), its cloud allowed 40 Mbit/s on a link of 5 that the
  // state (~1.9 Mbit/s: the status at 500 Hz, the ROS 2 views at 100 Hz) shares (tbf on the wire's
  // side towards the station: the direction the cloud goes)
  REQUIRE(Shell("tc -n " + ns.wire() + " qdisc add dev ws root tbf rate 5mbit burst 16kb latency 50ms") == 0);
  const std::string scenario = Scenario("vision_no_intrusion");
  const auto wire = StartWire(ns, 0.0, 0.0, 0.0, dir / "wire.out");
  auto cell_args = CellSite(ns, scenario, 12.0, dir / "cell.csv");
  cell_args.insert(cell_args.end(), {"--cloud-mbps", "40"});
  Process cell(cell_args, dir / "cell.out");
  Process station(StationSite(ns, scenario, 16.0), dir / "station.out");
  const int cell_status = cell.Wait(60.0);
  const int station_status = station.Wait(30.0);
  INFO("cell:\n" << cell.Output() << "\nstation:\n" << station.Output());
  REQUIRE(cell_status == 0);
  REQUIRE(station_status == 0);
  const std::string out = station.Output();
  const auto at = out.find(" clouds from the cell's cameras, ");
  REQUIRE(at != std::string::npos);
  const double clouds = std::stod(out.substr(out.rfind("station: ", at) + 9));
  const double points = std::stod(out.substr(at + 33));
  const std::string cell_out = cell.Output();
  const auto of = cell_out.find("each on average (of ");
  REQUIRE(of != std::string::npos);
  const double camera_points = std::stod(cell_out.substr(of + 20));
  const double status_p99 = P99AfterMs(out, "the cell's statuses' delay");
  const double command_p99 = P99AfterMs(cell.Output(), "commands' delay");
  MESSAGE(clouds << " clouds whole at the station, " << points << " points each of " << camera_points
                 << " from the cameras; status delay p99 " << status_p99 << " ms, command delay p99 " << command_p99
                 << " ms");
  CHECK(clouds >= 10);  // of ~30 the cameras made in 12 s
  // fewer points than the cameras gave (and the 40 Mbit/s budget allowed): the clouds shrank to
  // what 5 Mbit/s carries beside the state. Whole clouds (~10 800 points x 8 bytes at ~2.5 clouds/s,
  // each spread over 80 % of its period: ~2.2 Mbit/s while sending) beside the state's ~1.9 Mbit/s
  // nearly fit, so how far the link's feedback thins them varies: 2222 of 10826 here idle, 7665 of
  // 10815 in a CI run of 2026-12-17 where the station also saw a 3.5 s silence. Below 85 %: thinned.
  CHECK(points < 0.85 * camera_points);
  CHECK(points > 300);
  // the state was not queued behind the cloud. One cloud is ~55 kB, 90 ms of this 5 Mbit/s link:
  // a status queued behind one waits tens of ms, up to the tbf's 50 ms. Not queued, its delay is
  // the machine's: 2-3 ms alone, but the station's p99 was 16.2 ms in a CI run of 2026-12-17 (four
  // simulated cameras rendering on 2 cores beside both programs, on a VM that stalls up to 9.5 ms:
  // avteleop-bench wakeup). 25 ms: half the queue's bound, above the machine's.
  CHECK(status_p99 >= 0.0);
  CHECK(status_p99 < 25.0);
  CHECK(command_p99 < 25.0);
  CHECK(cell.Output().find("operator_link late") == std::string::npos);
}
