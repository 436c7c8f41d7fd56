// `avteleop report`: the numbers and figures of a run, from its log.
#include <doctest/doctest.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <sys/wait.h>

#include "avt/app/report.h"
#include "avt/base/error.h"
#include "test_support.h"

namespace {

int Run(const std::string& arguments) {
  const std::string command = std::string(AVT_EXECUTABLE) + " " + arguments + " > /dev/null 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

double JsonNumber(const std::string& json, const std::string& key) {
  const auto at = json.find("\"" + key + "\": ");
  REQUIRE_MESSAGE(at != std::string::npos, key);
  return std::stod(json.substr(at + key.size() + 4));
}

// width and height from a PNG's IHDR, or 0 when it is not a PNG
std::pair<int, int> PngSize(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  unsigned char header[24] = {};
  in.read(reinterpret_cast<char*>(header), sizeof header);
  const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (!in || std::memcmp(header, signature, 8) != 0) return {0, 0};
  auto be = [&](int at) { return (header[at] << 24) | (header[at + 1] << 16) | (header[at + 2] << 8) | header[at + 3]; };
  return {be(16), be(20)};
}

}  // namespace

TEST_CASE("the report of experiment 1: summary.json, report.md and the figures") {
  const auto dir = avt::test::ScratchDir("report_experiment1");
  REQUIRE(Run("run --headless --scenario " +
              (avt::test::SourceDir() / "assets/scenarios/experiment1_three_points.toml").string() + " --log " +
              (dir / "log.csv").string()) == 0);
  REQUIRE(Run("report " + (dir / "log.csv").string() + " --out " + (dir / "report").string()) == 0);
  std::ifstream in(dir / "report/summary.json");
  std::stringstream json;
  json << in.rdbuf();
  INFO(json.str());
  CHECK(JsonNumber(json.str(), "min_distance_mm") == doctest::Approx(2.03).epsilon(0.02));
  CHECK(JsonNumber(json.str(), "contact_force_mean_n") == doctest::Approx(4.65).epsilon(0.05));
  CHECK(JsonNumber(json.str(), "constraint_active_s") > 30.0);
  // the operator drags the tool: the stylus force saturates at the Touch's 1 N
  CHECK(JsonNumber(json.str(), "haptic_force_max_n") == doctest::Approx(1.0));
  for (const char* figure : {"distance.png", "pose.png", "trajectory.png", "trajectory_side.png", "accelerations.png", "force.png",
                             "haptic.png"}) {
    INFO(figure);
    const auto [w, h] = PngSize(dir / "report" / figure);
    CHECK(w >= 700);
    CHECK(h >= 300);
  }
  std::ifstream md(dir / "report/report.md");
  std::stringstream text;
  text << md.rdbuf();
  CHECK(text.str().find("![force](force.png)") != std::string::npos);
}

TEST_CASE("a file that is not a run log is refused with its name and line") {
  const auto dir = avt::test::ScratchDir("report_bad");
  std::ofstream(dir / "bad.csv") << "t,x\n0,1\n";
  CHECK_THROWS_WITH_AS(avt::app::WriteReport(dir / "bad.csv", dir), doctest::Contains("bad.csv:1"), avt::ConfigError);
  CHECK(Run("report " + (dir / "bad.csv").string()) == 1);
}
