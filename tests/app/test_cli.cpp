// The command line as a user runs it.
#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <array>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>
#include <sys/wait.h>

#include "avt/config/cell_config.h"
#include "avt/kinematics/chain.h"
#include "test_support.h"

namespace {

struct Output {
  int status;
  std::string text;
};

Output RunCli(const std::string& arguments) {
  const std::string command = std::string(AVT_EXECUTABLE) + " " + arguments + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  REQUIRE(pipe);
  std::string text;
  std::array<char, 512> buffer;
  while (fgets(buffer.data(), buffer.size(), pipe)) text += buffer.data();
  const int status = pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text};
}

std::string Read(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_CASE("the main job runs the default cell in closed loop and logs every control period") {
  const auto dir = avt::test::ScratchDir("cli_run");
  const auto out = RunCli("run --headless --duration 60 --out " + dir.string());
  INFO(out.text);
  REQUIRE(out.status == 0);
  CHECK(out.text.find("outputs: " + (dir / "log.csv").string()) != std::string::npos);
  std::ifstream log(dir / "log.csv");
  std::string header;
  std::getline(log, header);
  for (const char* column : {"t,q1,q2,q3,q4,q5,q6,", "x,y,z,roll,pitch,yaw", "x_ref,y_ref,z_ref,roll_ref,pitch_ref", "d,nx,ny,nz",
                             "phi_d,approach_active,fx,fy,fz,force_normal,haptic_fx,haptic_fy,haptic_fz,qdd_level1,qdd_level2,qdd_level3,state"}) {
    CHECK(header.find(column) != std::string::npos);
  }
  int rows = 0, automatic = 0;
  double min_d = 1e9, last_z = 0, last_z_ref = 0;
  for (const auto& cells : avt::test::ReadCsvLog(dir / "log.csv")) {
    ++rows;
    min_d = std::min(min_d, cells.Number("d"));
    if (cells["state"] == "automatic") ++automatic;
    last_z = cells.Number("z");
    last_z_ref = cells.Number("z_ref");
  }
  CHECK(rows == 6000);                // 60 s at the controller's 10 ms
  CHECK(automatic > 5900);            // no operator: the automatic mode drove it all along
  CHECK(min_d > 0.002 - 0.0005);      // never closer than eps_d minus the sliding band
  CHECK(std::abs(last_z - last_z_ref) < 0.002);  // done: retreated above the last point
}

TEST_CASE("the reach study of the default cell") {
  const auto dir = avt::test::ScratchDir("cli_reach");
  const auto out = RunCli("reach --out " + dir.string());
  INFO(out.text);
  CHECK(out.status == 0);
  const std::string json = Read(dir / "summary.json");
  const auto at = json.find("\"reachable_fraction\": ");
  REQUIRE(at != std::string::npos);
  const double fraction = std::stod(json.substr(at + 22));
  CHECK(fraction > 0.9);
  CHECK(fraction < 1.0);  // the far corners are beyond the KR6's 0.9 m reach
  const std::string csv = Read(dir / "reach.csv");
  CHECK(std::count(csv.begin(), csv.end(), '\n') > 100);
}

TEST_CASE("forward kinematics from the command line") {
  const auto out = RunCli("fk 0 -1.5707963267948966 1.5707963267948966 0 1.5707963267948966 0");
  INFO(out.text);
  CHECK(out.status == 0);
  CHECK(out.text.find("x 0.445000 y 0.000000 z 0.632000") != std::string::npos);
  CHECK(RunCli("fk 0 0 0").status != 0);
}

TEST_CASE("a bad cell config or a bad command fails with a message") {
  const auto dir = avt::test::ScratchDir("cli_bad");
  std::ofstream(dir / "cell.toml") << "[robot]\nurdf = \"nowhere.urdf\"\n";
  const auto out = RunCli("run --headless --cell " + (dir / "cell.toml").string());
  CHECK(out.status == 1);
  CHECK(out.text.find("cell.toml:2: robot.urdf: no such file") != std::string::npos);
  std::ofstream(dir / "scenario.toml") << "cell = \"nowhere.toml\"\nduration = 10\n";
  const auto bad_scenario = RunCli("run --headless --scenario " + (dir / "scenario.toml").string());
  CHECK(bad_scenario.status == 1);
  CHECK(bad_scenario.text.find("scenario.toml:1: cell: no such file") != std::string::npos);
  CHECK(RunCli("frobnicate").status == 2);
  CHECK(RunCli("run --bogus").status == 2);
  CHECK(RunCli("version").text.find("avteleop 0.1.0") != std::string::npos);
}

TEST_CASE("a log that cannot be written makes the run fail, saying how much was written") {
  if (!std::filesystem::exists("/dev/full")) return;
  const auto out = RunCli("run --headless --duration 2 --log /dev/full");
  INFO(out.text);
  CHECK(out.status != 0);
  CHECK(out.text.find("the log is incomplete") != std::string::npos);
  CHECK(out.text.find("/dev/full") != std::string::npos);
}

namespace {

// The default cell with `line` replaced (the first line that starts with `prefix`), its relative
// paths made absolute.
std::filesystem::path CellWith(const std::filesystem::path& dir, const std::string& prefix, const std::string& line) {
  const auto assets = avt::test::SourceDir() / "assets";
  std::ifstream in(assets / "cells/default.toml");
  std::ofstream out(dir / "cell.toml");
  bool replaced = false;
  for (std::string l; std::getline(in, l);) {
    for (size_t at; (at = l.find("\"../")) != std::string::npos;) l.replace(at, 4, "\"" + assets.string() + "/");
    if (!replaced && l.rfind(prefix, 0) == 0) {
      l = line;
      replaced = true;
    }
    out << l << "\n";
  }
  return dir / "cell.toml";
}

}  // namespace

TEST_CASE("hostile inputs on the command line: devices, folders, a home outside the limits; each named, at once") {
  const auto dir = avt::test::ScratchDir("cli_hostile");
  const auto start = std::chrono::steady_clock::now();
  const auto zero_cell = RunCli("run --headless --cell /dev/zero");
  CHECK(zero_cell.status == 1);
  CHECK(zero_cell.text.find("/dev/zero") != std::string::npos);
  CHECK(zero_cell.text.find("character device") != std::string::npos);
  const auto zero_urdf = RunCli("run --headless --cell " + CellWith(dir, "urdf = ", "urdf = \"/dev/zero\"").string());
  CHECK(zero_urdf.status == 1);
  CHECK(zero_urdf.text.find("robot.urdf: not a regular file") != std::string::npos);
  const auto folder_urdf = RunCli("run --headless --cell " + CellWith(dir, "urdf = ", "urdf = \"/tmp\"").string());
  CHECK(folder_urdf.text.find("robot.urdf: not a regular file (a folder)") != std::string::npos);
  const auto home = RunCli("run --headless --duration 1 --cell " +
                           CellWith(dir, "home = ", "home = [0.0, -1.5707963, 1.5707963, 0.0, 1.5707963, 12.0]").string());
  INFO(home.text);
  CHECK(home.status == 1);
  CHECK(home.text.find("robot.home: is outside the joint limits") != std::string::npos);
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(20));
}

TEST_CASE("a plugin whose activate hangs is named and the host ends, instead of hanging with it") {
  const auto file = avt::test::BinaryDir() / "tests/plugin_host/plugins/test_plugin_activate_hang.so";
  REQUIRE(std::filesystem::exists(file));
  const auto start = std::chrono::steady_clock::now();
  setenv("AVT_PLUGIN_TIMEOUT_S", "0.5", 1);
  const auto out = RunCli("plugins check " + file.string());
  unsetenv("AVT_PLUGIN_TIMEOUT_S");
  INFO(out.text);
  CHECK(out.status == 1);
  CHECK(out.text.find("activate did not return within 0.5 s (the plugin hangs)") != std::string::npos);
  CHECK(out.text.find("test_plugin_activate_hang.so") != std::string::npos);
  CHECK(std::chrono::steady_clock::now() - start < std::chrono::seconds(10));
}

TEST_CASE("a cell truncated before its [plugins] is an error for a run, not a reach study") {
  const auto dir = avt::test::ScratchDir("cli_truncated");
  const auto assets = avt::test::SourceDir() / "assets";
  std::ofstream(dir / "cell.toml") << "[robot]\nurdf = \"" << (assets / "robots/kr6r900sixx/kr6r900sixx.urdf").string()
                                   << "\"\nbase_link = \"base_link\"\ntip_link = \"polisher_tcp\"\n[workpiece]\nmesh = \""
                                   << (assets / "workpieces/door_panel.obj").string() << "\"\n";
  const auto out = RunCli("run --headless --cell " + (dir / "cell.toml").string());
  INFO(out.text);
  CHECK(out.status == 1);
  CHECK(out.text.find("plugins: the cell has no [plugins.*]") != std::string::npos);
}

TEST_CASE("--help, -h and --version are answers, not errors (issue 20: `avteleop --help` was one)") {
  for (const char* flag : {"--help", "-h", "help"}) {
    const auto out = RunCli(flag);
    INFO(flag << ": " << out.text);
    CHECK(out.status == 0);
    CHECK(out.text.find("snapshot") != std::string::npos);  // the usage, with its commands
  }
  const auto version = RunCli("--version");
  CHECK(version.status == 0);
  CHECK(version.text.rfind("avteleop ", 0) == 0);
  // any other leading option is still the main job's (and a wrong one says so)
  const auto wrong = RunCli("--no-such-option");
  CHECK(wrong.status != 0);
  CHECK(wrong.text.find("--no-such-option") != std::string::npos);
}

TEST_CASE("a run's faults: a scenario that injects them exits 0 saying so (a fault elsewhere: exit 3, tests/app/test_drivers)") {
  const auto dir = avt::test::ScratchDir("cli_faults");
  const auto out = RunCli("run --headless --scenario " + (avt::test::SourceDir() / "assets/scenarios/faults.toml").string() +
                          " --duration 30 --out " + dir.string());
  INFO(out.text);
  CHECK(out.status == 0);
  CHECK(out.text.find("faults (expected): 3 stop(s) for a fault, the first at") != std::string::npos);
  CHECK(out.text.find("watchdog: vision late") != std::string::npos);
}

TEST_CASE("a run on the wall clock that falls behind real time says so, by how much (issue 20: it said nothing)") {
  const auto dir = avt::test::ScratchDir("cli_behind");
  // the process is stopped for 0.3 s mid-run (SIGSTOP: a machine that stalls): the loop is behind
  // by that much when it runs again
  const std::string run = std::string(AVT_EXECUTABLE) + " run --realtime --duration 1.5 --out " + dir.string();
  const std::string script = "sh -c '" + run + " & pid=$!; sleep 0.5; kill -STOP $pid; sleep 0.3; kill -CONT $pid; wait $pid' 2>&1";
  FILE* pipe = popen(script.c_str(), "r");
  REQUIRE(pipe);
  std::string text;
  std::array<char, 512> buffer;
  while (fgets(buffer.data(), buffer.size(), pipe)) text += buffer.data();
  pclose(pipe);
  INFO(text);
  const size_t at = text.find("warning: the loop fell behind real time: ");
  REQUIRE(at != std::string::npos);
  const size_t worst = text.find("the worst by ", at);
  REQUIRE(worst != std::string::npos);
  CHECK(std::stod(text.substr(worst + 13)) >= 250.0);  // ms: the stall
  // in simulated time nobody is behind
  const auto simulated = RunCli("run --headless --duration 1.5 --out " + dir.string());
  CHECK(simulated.text.find("fell behind") == std::string::npos);
}

TEST_CASE("a tip link whose z axis is not the tool's approach axis is warned about (issue 20)") {
  const auto dir = avt::test::ScratchDir("cli_tool_axis");
  const auto flange = RunCli("run --headless --duration 0.5 --cell " +
                             CellWith(dir, "tip_link = ", "tip_link = \"link_6\"").string() + " --out " + dir.string());
  INFO(flange.text);
  CHECK(flange.text.find("warning: ") != std::string::npos);
  CHECK(flange.text.find("robot.tip_link 'link_6': its z axis is 90 deg from the axis of the last joint 'a6'") !=
        std::string::npos);
  // the shipped cell's polisher TCP: no such warning
  const auto tcp = RunCli("run --headless --duration 0.5 --out " + dir.string());
  CHECK(tcp.text.find("robot.tip_link") == std::string::npos);
}

TEST_CASE("the main job (avteleop alone) ends saying what to look at next (issue 20: a bare CSV and nothing else)") {
  const auto dir = avt::test::ScratchDir("cli_main_job");
  const auto out = RunCli("");  // from the test's folder: the outputs land in its avteleop-out/
  INFO(out.text);
  CHECK(out.status == 0);
  CHECK(out.text.find("[avteleop] next: `avteleop report avteleop-out/headless-demo/log.csv`") != std::string::npos);
  CHECK(out.text.find("`avteleop gui`") != std::string::npos);
  // a run given its own arguments is not told
  CHECK(RunCli("run --headless --duration 0.2 --out " + dir.string()).text.find("[avteleop] next:") == std::string::npos);
}

TEST_CASE("the main job on a 6R cobot and a 7R arm from ROS packages: d never below eps_d, no joint limit passed (issue 20)") {
  for (const char* name : {"ros_cobot", "ros_7r"}) {
    CAPTURE(name);
    const auto dir = avt::test::ScratchDir(std::string("cli_main_job_") + name);
    const auto cell_file = avt::test::TestDataDir() / "app/data" / (std::string(name) + ".toml");
    const auto out = RunCli("run --headless --duration 60 --cell " + cell_file.string() + " --out " + dir.string());
    INFO(out.text);
    REQUIRE(out.status == 0);
    CHECK(out.text.find("robot.tip_link") == std::string::npos);  // its polisher TCP points along the last axis
    const auto cell = avt::config::LoadCellConfig(cell_file);
    const auto chain = avt::kinematics::Chain::FromUrdfFile(cell.robot.urdf, cell.robot.base_link, cell.robot.tip_link);
    const auto rows = avt::test::ReadCsvLog(dir / "log.csv");
    REQUIRE(rows.size() == 6000);
    double min_d = 1e9, max_force = 0.0, worst_limit = 1e9;
    for (const auto& row : rows) {
      min_d = std::min(min_d, row.Number("d"));
      if (!row["force_normal"].empty()) max_force = std::max(max_force, row.Number("force_normal"));
      for (int i = 0; i < chain.num_joints(); ++i) {
        const double q = row.Number("q" + std::to_string(i + 1));
        const auto& j = chain.joint(i);
        worst_limit = std::min({worst_limit, q - j.lower, j.upper - q});
      }
    }
    MESSAGE(name << ": closest " << min_d * 1e3 << " mm, largest force " << max_force << " N, nearest a joint limit "
                 << worst_limit << " rad");
    CHECK(min_d >= 0.0019);     // eps_d = 2 mm, Level 2 (the default cell: 2.02 mm)
    CHECK(max_force > 1.0);     // the pad reached the door
    CHECK(worst_limit >= 0.0);  // inside every joint's limits, all along
  }
}
