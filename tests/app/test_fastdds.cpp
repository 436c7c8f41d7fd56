// An independent DDS reads and drives the cell: tests/link/fastdds_peer.cpp, on eProsima Fast DDS
// (ROS 2's default middleware) with its own CDR code, against `avteleop cell` on loopback,
// security off (docs/DEPLOYMENT.md, "ROS 2"). It is the station here: its command, anchored on
// the tool pose it read, engages the robot and moves the tool 3 cm along x, as the station's would.
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <doctest/doctest.h>

#include "processes.h"
#include "test_support.h"

namespace {

using namespace avt::test::processes;

struct JointState {
  double stamp = 0.0;
  std::string frame;
  std::vector<std::string> names;
  std::vector<double> q;
};

std::vector<JointState> ReadPeer(const std::filesystem::path& file) {
  std::vector<JointState> out;
  std::ifstream in(file);
  std::string line;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string field;
    JointState j;
    std::getline(s, field, ',');
    j.stamp = std::stod(field);
    std::getline(s, j.frame, ',');
    while (std::getline(s, field, ',')) {
      const size_t eq = field.find('=');
      j.names.push_back(field.substr(0, eq));
      j.q.push_back(std::stod(field.substr(eq + 1)));
    }
    out.push_back(j);
  }
  return out;
}

// What the peer decoded against the cell's log: the URDF's joint names, frame base_link, joint
// values the cell logged — each within the span of four of the log's rows around it, widened by
// what the joint can move between two rows (the log holds every 5th period of 2 ms, 10 ms apart:
// a joint state taken between two rows where the joint turns lies beyond both, by at most an
// eighth of the rows' second difference for a constant acceleration; a quarter is allowed, and
// 1e-6 for the log's six decimals). Without the widening, 3 of ~700 states fell outside on a quiet
// machine (5e-6 rad past the rows, at the joints' turning points) and 10 of 710 in a loaded CI
// run, where the station's commands come in bursts and the joints turn more often; with it, none
// of those runs' states. At most 1 % are let be (the last state the cell sends can be the
// one after the log's last row: 1 of 719 in a run here); in a run of >= 100 consecutive ones.
void CheckJointStates(const std::vector<JointState>& states, const std::vector<avt::test::CsvRow>& rows) {
  REQUIRE(rows.size() > 100);
  const char* const columns[] = {"q1", "q2", "q3", "q4", "q5", "q6"};
  std::vector<std::array<double, 6>> q(rows.size());
  for (size_t r = 0; r < rows.size(); ++r) {
    for (size_t k = 0; k < 6; ++k) q[r][k] = rows[r].Number(columns[k]);
  }
  const auto in_log = [&](const JointState& j) {
    for (size_t r = 0; r + 3 < rows.size(); ++r) {
      bool all = true;
      for (size_t k = 0; k < 6 && all; ++k) {
        double lo = 1e9, hi = -1e9, turn = 0.0;
        for (size_t e = r; e <= r + 3; ++e) {
          lo = std::min(lo, q[e][k]);
          hi = std::max(hi, q[e][k]);
          if (e > 0 && e + 1 < rows.size()) turn = std::max(turn, std::fabs(q[e + 1][k] - 2.0 * q[e][k] + q[e - 1][k]));
        }
        const double margin = 1e-6 + 0.25 * turn;
        all = j.q[k] >= lo - margin && j.q[k] <= hi + margin;
      }
      if (all) return true;
    }
    return false;
  };
  size_t run = 0, longest = 0, matching = 0;
  bool moving_matched = false;
  for (size_t i = 0; i < states.size(); ++i) {
    const auto& j = states[i];
    REQUIRE(j.names == std::vector<std::string>{"a1", "a2", "a3", "a4", "a5", "a6"});
    CHECK(j.frame == "base_link");
    const bool ok = in_log(j);
    matching += ok;
    if (!ok) MESSAGE("joint state " << i << " of " << states.size() << " is not in the log: q2 " << j.q[1] << " q3 " << j.q[2]);
    bool moved = false;
    for (size_t k = 0; i > 0 && k < 6; ++k) moved = moved || std::fabs(j.q[k] - states[i - 1].q[k]) > 1e-7;
    if (ok && moved) moving_matched = true;
    // consecutive: every ROS 2 view of the cell (at most 100 Hz) arrived, 10 ms apart
    const bool next = i > 0 && j.stamp - states[i - 1].stamp < 0.015;
    run = ok && (next || run == 0) ? run + 1 : (ok ? 1 : 0);
    longest = std::max(longest, run);
  }
  MESSAGE(states.size() << " joint states decoded by Fast DDS, " << matching << " match the cell's log, longest run of "
                        << longest << " consecutive");
  CHECK(longest >= 100);
  CHECK(matching >= states.size() * 99 / 100);
  CHECK(moving_matched);  // and while the robot moved, not only at rest
}

}  // namespace

TEST_CASE("Fast DDS: a ROS 2-style peer reads the cell's joint states and its command moves the robot") {
  if (!std::filesystem::exists(Bin("fastdds_peer"))) {
    MESSAGE("skipped: built without Fast DDS (libfastrtps-dev)");
    return;
  }
  const auto dir = avt::test::ScratchDir("fastdds_interop");
  const std::string domain = std::to_string(100 + getpid() % 50);
  const std::string cell_file = (avt::test::SourceDir() / "assets/cells/teleoperation.toml").string();
  Process cell({Bin("avteleop"), "cell", "--cell", cell_file, "--duration", "8", "--wait", "20", "--domain", domain, "--log",
                (dir / "cell.csv").string()},
               dir / "cell.out");
  Process peer({Bin("fastdds_peer"), "--domain", domain, "--for", "10", "--move", "0.03", "--out",
                (dir / "peer.csv").string()},
               dir / "peer.out");
  const int peer_status = peer.Wait(40.0);
  const int cell_status = cell.Wait(30.0);
  INFO("cell:\n" << cell.Output() << "\npeer:\n" << peer.Output());
  REQUIRE(peer_status == 0);
  REQUIRE(cell_status == 0);
  const auto rows = avt::test::ReadCsvLog(dir / "cell.csv");
  CheckJointStates(ReadPeer(dir / "peer.csv"), rows);
  // the peer's command moved the robot: engaged, the tool 3 cm along x from where it was anchored
  bool engaged = false;
  for (const auto& r : rows) engaged = engaged || r["indicator"] == "engaged";
  CHECK(engaged);
  const double dx = rows.back().Number("x") - rows.front().Number("x");
  const double dy = rows.back().Number("y") - rows.front().Number("y");
  const double dz = rows.back().Number("z") - rows.front().Number("z");
  MESSAGE("the tool moved " << dx * 1e3 << ", " << dy * 1e3 << ", " << dz * 1e3 << " mm (asked: 30, 0, 0)");
  CHECK(std::fabs(dx - 0.03) < 0.003);
  CHECK(std::fabs(dy) < 0.003);
  CHECK(std::fabs(dz) < 0.003);
  CHECK(cell.Output().find("1 station session(s)") != std::string::npos);
}

TEST_CASE("Fast DDS with DDS Security: a viewer's credentials read the secured cell; the command is denied it") {
  if (!std::filesystem::exists(Bin("fastdds_peer"))) {
    MESSAGE("skipped: built without Fast DDS (libfastrtps-dev)");
    return;
  }
  // Fast DDS's own security plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC) with the files
  // `avteleop security issue DIR viewer --role viewer` made: what a secured ROS 2 node holds
  const auto dir = avt::test::ScratchDir("fastdds_secured");
  const auto credentials = dir / "credentials";
  const std::string q = " >" + (dir / "security.out").string() + " 2>&1";
  REQUIRE(Shell(Bin("avteleop") + " security init " + credentials.string() + q) == 0);
  REQUIRE(Shell(Bin("avteleop") + " security issue " + credentials.string() + " viewer --role viewer" + q) == 0);
  const std::string domain = std::to_string(150 + getpid() % 50);
  const std::string scenario = Scenario("experiment1_three_points");
  Process cell({Bin("avteleop"), "cell", "--scenario", scenario, "--duration", "8", "--wait", "20", "--domain", domain,
                "--security", credentials.string(), "--log", (dir / "cell.csv").string()},
               dir / "cell.out");
  Process station({Bin("avteleop"), "station", "--scenario", scenario, "--duration", "8", "--wait", "20", "--domain", domain,
                   "--security", credentials.string()},
                  dir / "station.out");
  Process peer({Bin("fastdds_peer"), "--domain", domain, "--for", "9", "--move", "0.03", "--out", (dir / "peer.csv").string(),
                "--credentials", credentials.string(), "viewer"},
               dir / "peer.out");
  const int peer_status = peer.Wait(40.0);
  const int cell_status = cell.Wait(30.0);
  const int station_status = station.Wait(30.0);
  INFO("cell:\n" << cell.Output() << "\npeer:\n" << peer.Output());
  REQUIRE(peer_status == 0);
  REQUIRE(cell_status == 0);
  REQUIRE(station_status == 0);
  CheckJointStates(ReadPeer(dir / "peer.csv"), avt::test::ReadCsvLog(dir / "cell.csv"));
  // its own access control refused it the command's writer; the cell heard one station
  CHECK(peer.Output().find("no writer of rt/avteleop/operator_command: refused") != std::string::npos);
  CHECK(cell.Output().find("1 station session(s), 0 participant(s) refused") != std::string::npos);
}
