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

TEST_CASE("hostile documents: deep nesting and huge integers get clean errors, no crash") {
  // 50 000 levels of dotted keys, arrays and inline tables overflowed toml++'s stack before
  std::string dotted = "a";
  for (int i = 0; i < 50000; ++i) dotted += ".a";
  CHECK_THROWS_WITH_AS(Document::ParseString(dotted + " = 1\n", "deep.toml"), doctest::Contains("nested deeper than 64"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(Document::ParseString("[" + dotted + "]\n", "deep.toml"), doctest::Contains("nested deeper"),
                       ConfigError);
  CHECK_THROWS_WITH_AS(Document::ParseString("x = " + std::string(50000, '[') + std::string(50000, ']') + "\n", "deep.toml"),
                       doctest::Contains("nested deeper"), ConfigError);
  std::string inline_tables = "x = ";
  for (int i = 0; i < 50000; ++i) inline_tables += "{a = ";
  CHECK_THROWS_WITH_AS(Document::ParseString(inline_tables + "1\n", "deep.toml"), doctest::Contains("nested deeper"),
                       ConfigError);
  // what real files have still parses: dots in numbers and strings, nested arrays of a few levels
  auto ok = Document::ParseString("a.b.c = 1.5\nname = \"x.y.z [[[\"\nq = [[1.0, 2.0], [3.0]]\n# a.b.c.d [[[[\n",
                                  "fine.toml");
  CHECK(ok->root().RequireTable("a").RequireTable("b").RequireDouble("c") == 1.5);
  // integers beyond +-2^53 are not exact numbers: refused, not undefined behaviour
  const auto e = ErrorOf("[robot]\nbase_link = \"b\"\nrate = -9007199254740993\n", ReadRobot);
  CHECK(e.field() == "robot.rate");
  CHECK(std::string(e.what()).find("2^53") != std::string::npos);
  const auto v = ErrorOf("[robot]\nbase_link = \"b\"\nxyz = [1, 9007199254740993, 0]\n", ReadRobot);
  CHECK(v.field() == "robot.xyz");
  auto exact = Document::ParseString("[robot]\nbase_link = \"b\"\nrate = 9007199254740992\n", "cell.toml");
  CHECK(exact->root().RequireTable("robot").RequireDouble("rate") == 9007199254740992.0);
}
