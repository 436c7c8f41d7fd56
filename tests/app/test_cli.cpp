// The command line as a user runs it.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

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

TEST_CASE("the headless demo runs on the default cell, says where its outputs are") {
  const auto dir = avt::test::ScratchDir("cli_run");
  const auto out = RunCli("run --headless --out " + dir.string());
  INFO(out.text);
  CHECK(out.status == 0);
  CHECK(out.text.find("outputs: " + (dir / "reach.csv").string()) != std::string::npos);
  const std::string json = Read(dir / "summary.json");
  CHECK(json.find("\"samples\": ") != std::string::npos);
  // the door lies in front of the robot: most of it is reachable with the tool perpendicular
  const auto at = json.find("\"reachable_fraction\": ");
  REQUIRE(at != std::string::npos);
  const double fraction = std::stod(json.substr(at + 22));
  CHECK(fraction > 0.8);
  CHECK(fraction < 1.0);  // the far corners are beyond the KR6's 0.9 m reach
  // one row per sample plus the header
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
  CHECK(RunCli("frobnicate").status == 2);
  CHECK(RunCli("run --bogus").status == 2);
  CHECK(RunCli("version").text.find("avteleop 0.1.0") != std::string::npos);
}
