// Strict TOML reading: every failure names the file, the line and the key.
#include <doctest/doctest.h>

#include "avt/config/document.h"

using avt::ConfigError;
using avt::config::Document;

namespace {

ConfigError ErrorOf(const std::string& text, void (*read)(const avt::config::Table&)) {
  auto doc = Document::ParseString(text, "cell.toml");
  try {
    read(doc->root());
    doc->RejectUnknownKeys();
  } catch (const ConfigError& e) {
    return e;
  }
  FAIL("no error");
  return ConfigError("", "", "");
}

void ReadRobot(const avt::config::Table& root) {
  const auto robot = root.RequireTable("robot");
  robot.RequireString("base_link");
  robot.GetDouble("rate", 100.0);
  robot.GetVec3("xyz", {0, 0, 0});
}

}  // namespace

TEST_CASE("a misspelt key is reported with its file, line and dotted path") {
  const auto e = ErrorOf("[robot]\nbase_link = \"base\"\n\nbase_lnk = \"oops\"\n", ReadRobot);
  CHECK(e.file() == "cell.toml");
  CHECK(e.field() == "robot.base_lnk");
  CHECK(e.line() == 4);
  CHECK(std::string(e.what()) == "[avteleop] cell.toml:4: robot.base_lnk: unknown key (misspelt, or not valid here)");
}

TEST_CASE("an unknown section is reported, the first unknown key by line") {
  const auto e = ErrorOf("zeta = 1\n[robot]\nbase_link = \"b\"\n[robott]\nx = 1\n", ReadRobot);
  CHECK(e.field() == "zeta");
  CHECK(e.line() == 1);
  const auto e2 = ErrorOf("[robot]\nbase_link = \"b\"\n[robott]\nx = 1\n", ReadRobot);
  CHECK(e2.field() == "robott");
  CHECK(e2.line() == 3);
}

TEST_CASE("wrong types, missing keys, non-finite numbers and bad arrays") {
  CHECK(ErrorOf("[robot]\nbase_link = 3\n", ReadRobot).reason() == "expected a string, found an integer");
  CHECK(ErrorOf("[robot]\n", ReadRobot).reason() == "required key is missing");
  CHECK(ErrorOf("robot = 1\n", ReadRobot).reason() == "expected a table, found an integer");
  const auto nan = ErrorOf("[robot]\nbase_link = \"b\"\nrate = nan\n", ReadRobot);
  CHECK(nan.field() == "robot.rate");
  CHECK(nan.line() == 3);
  CHECK(nan.reason() == "must be a finite number");
  CHECK(ErrorOf("[robot]\nbase_link = \"b\"\nxyz = [1, 2]\n", ReadRobot).reason() ==
        "expected an array of 3 numbers");
  CHECK(ErrorOf("[robot]\nbase_link = \"b\"\nxyz = [1, \"2\", 3]\n", ReadRobot).reason() ==
        "element 1 is not a number");
}

TEST_CASE("a TOML syntax error names the line") {
  try {
    Document::ParseString("[robot]\nbase_link = \n", "broken.toml");
    FAIL("no error");
  } catch (const ConfigError& e) {
    CHECK(e.file() == "broken.toml");
    CHECK(e.line() == 2);
  }
}

TEST_CASE("integers are numbers, and everything read is accepted") {
  auto doc = Document::ParseString("[robot]\nbase_link = \"b\"\nrate = 250\n", "ok.toml");
  const auto robot = doc->root().RequireTable("robot");
  CHECK(robot.RequireString("base_link") == "b");
  CHECK(robot.GetDouble("rate", 0) == 250.0);
  CHECK_NOTHROW(doc->RejectUnknownKeys());
}
