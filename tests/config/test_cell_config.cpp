// The cell config schema, on the shipped default and on broken copies of it.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>

#include "avt/base/error.h"
#include "avt/config/cell_config.h"
#include "avt/config/scenario_config.h"
#include "test_support.h"
#include "test_support.h"

namespace {

std::string DefaultText() {
  std::ifstream in(avt::config::DefaultCellConfigPath());
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Writes `text` next to the default cell (so its relative paths resolve) and loads it.
avt::ConfigError LoadError(const std::string& text) {
  const auto file = avt::config::DefaultCellConfigPath().parent_path() / "test_scratch_cell.toml";
  std::ofstream(file) << text;
  try {
    avt::config::LoadCellConfig(file);
  } catch (const avt::ConfigError& e) {
    std::filesystem::remove(file);
    CHECK(e.file() == file.string());
    return e;
  }
  std::filesystem::remove(file);
  FAIL("no error");
  return avt::ConfigError("", "", "");
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("the default cell loads and its paths resolve") {
  const auto cell = avt::config::LoadCellConfig(avt::config::DefaultCellConfigPath());
  CHECK(cell.name == "kr6-door-polishing");
  CHECK(cell.robot.tip_link == "polisher_tcp");
  CHECK(cell.robot.joints == 6);
  CHECK(cell.robot.home.size() == 6);
  CHECK(std::filesystem::exists(cell.robot.urdf));
  CHECK(std::filesystem::exists(cell.workpiece.mesh));
  REQUIRE(cell.table.has_value());
  CHECK(cell.workpiece.X_BO.xyz[0] == doctest::Approx(0.5));
}

TEST_CASE("broken cell configs name the key") {
  const std::string text = DefaultText();
  auto e = LoadError(Replace(text, "tip_link", "tip_lnk"));
  CHECK(e.field() == "robot.tip_link");  // the required key is missing first
  e = LoadError(Replace(text, "joints = 6", "joints = 6\nspeed = 2"));
  CHECK(e.field() == "robot.speed");
  CHECK(e.line() > 0);
  e = LoadError(Replace(text, "door_panel.obj", "no_such_door.obj"));
  CHECK(e.field() == "workpiece.mesh");
  CHECK(e.reason().find("no such file") != std::string::npos);
  e = LoadError(Replace(text, "joints = 6", "joints = 9"));
  CHECK(e.field() == "robot.joints");
  e = LoadError(Replace(text, "home = [0.0, -1.5707963,", "home = [-1.5707963,"));
  CHECK(e.field() == "robot.home");
  CHECK(e.reason() == "has 5 values for 6 joints");
  e = LoadError(text + "\n[vision]\ndisplay_stride = 17\n");
  CHECK(e.field() == "vision.display_stride");
  e = LoadError(text + "\n[vision]\ndisplay_stride = -1\n");
  CHECK(e.field() == "vision.display_stride");
}

TEST_CASE("[packages]: each name a folder, relative to the cell file; a missing one named") {
  const std::string text = DefaultText() + "\n[packages]\nkr6 = \"../robots\"\n";
  const auto file = avt::config::DefaultCellConfigPath().parent_path() / "test_scratch_packages.toml";
  std::ofstream(file) << text;
  const auto cell = avt::config::LoadCellConfig(file);
  std::filesystem::remove(file);
  REQUIRE(cell.robot.packages.size() == 1);
  CHECK(cell.robot.packages[0].first == "kr6");
  CHECK(cell.robot.packages[0].second == (avt::config::DefaultCellConfigPath().parent_path() / "../robots").lexically_normal());
  const auto e = LoadError(DefaultText() + "\n[packages]\nmy_robot = \"../no_such_folder\"\n");
  CHECK(e.field() == "packages.my_robot");
  CHECK(e.reason().find("no such folder") != std::string::npos);
}

TEST_CASE("scenarios: the shipped one loads, broken ones name the file, line and key") {
  const auto shipped = avt::test::SourceDir() / "assets/scenarios/experiment1_three_points.toml";
  const auto scenario = avt::config::LoadScenarioConfig(shipped);
  CHECK(scenario.has_operator);
  CHECK(scenario.operator_script.steps.size() == 15);
  CHECK(std::filesystem::exists(scenario.cell));

  const auto dir = avt::test::ScratchDir("scenario_config");
  const std::string cell = (avt::test::SourceDir() / "assets/cells/teleoperation.toml").string();
  auto error_of = [&](const std::string& text) {
    std::ofstream(dir / "s.toml") << "cell = \"" << cell << "\"\nduration = 10\n" << text;
    try {
      avt::config::LoadScenarioConfig(dir / "s.toml");
    } catch (const avt::ConfigError& e) {
      return e;
    }
    FAIL("no error");
    return avt::ConfigError("", "", "");
  };
  auto e = error_of("[operator]\n[[operator.step]]\naction = \"wait\"\ntime = 1\n[[operator.step]]\naction = \"wait\"\ntme = 1\n");
  CHECK(e.field() == "operator.step[1].time");  // the required key is missing first
  e = error_of("[operator]\n[[operator.step]]\naction = \"wait\"\ntime = 1\nspeeed = 2\n");
  CHECK(e.field() == "operator.step[0].speeed");
  CHECK(e.line() == 7);
  e = error_of("[operator]\n[[operator.step]]\naction = \"jump\"\n");
  CHECK(e.field() == "operator.step[0].action");
  CHECK(e.reason().find("unknown action 'jump'") != std::string::npos);
  e = error_of("[operator]\n[[operator.step]]\naction = \"move\"\nto = [1, 2]\n");
  CHECK(e.field() == "operator.step[0].to");
  e = error_of("[operatr]\n");
  CHECK(e.field() == "operatr");
  e = error_of("[[fault]]\nkind = \"earthquake\"\nstart = 1\nduration = 1\n");
  CHECK(e.field() == "fault[0].kind");
  CHECK(e.line() == 4);
  e = error_of("[[fault]]\nkind = \"vision_nan\"\nstart = 1\n");
  CHECK(e.field() == "fault[0].duration");
}
