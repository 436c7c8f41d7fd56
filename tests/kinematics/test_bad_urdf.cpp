// A broken URDF fails with a ConfigError naming the file and the problem, never a crash.
// Each case is the KR6's URDF with one thing broken, written to a file of its own.
#include <doctest/doctest.h>

#include <fstream>
#include <sstream>

#include "avt/base/error.h"
#include "avt/base/input_file.h"
#include "test_support.h"
#include "kinematics_fixtures.h"

using avt::kinematics::Chain;

namespace {

std::string Kr6Text() {
  std::ifstream in(avt::test::SourceDir() / "assets/robots/kr6r900sixx/kr6r900sixx.urdf");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, "fixture text not found: " << from);
  return text.replace(at, from.size(), to);
}

std::string Cut(std::string text, const std::string& from, const std::string& until) {
  const auto a = text.find(from);
  REQUIRE(a != std::string::npos);
  const auto b = text.find(until, a);
  REQUIRE(b != std::string::npos);
  return text.erase(a, b + until.size() - a);
}

// Loads `text` from a file named `name` and returns the error message (fails if none).
std::string LoadError(const std::string& name, const std::string& text, const std::string& tip = "polisher_tcp",
                      int joints = 6) {
  const auto dir = avt::test::ScratchDir("bad_urdf");
  const auto file = dir / name;
  std::ofstream(file) << text;
  try {
    Chain::FromUrdfFile(file, "base_link", tip, joints);
  } catch (const avt::ConfigError& e) {
    CHECK(e.file() == file.string());
    const std::string message = e.what();
    CHECK(message.find(file.string()) != std::string::npos);
    return message;
  }
  FAIL("no error for " << name);
  return {};
}

bool Has(const std::string& message, const std::string& part) {
  INFO(message);
  return message.find(part) != std::string::npos;
}

}  // namespace

TEST_CASE("a file that does not exist") {
  try {
    Chain::FromUrdfFile("/nonexistent/robot.urdf", "base_link", "tool0");
    FAIL("no error");
  } catch (const avt::ConfigError& e) {
    CHECK(Has(e.what(), "/nonexistent/robot.urdf"));
    CHECK(Has(e.what(), "a URDF that does not exist"));
  }
}

TEST_CASE("a folder or a device as the URDF is refused before the parser sees it") {
  for (const char* path : {"/tmp", "/dev/zero"}) {
    CAPTURE(path);
    try {
      Chain::FromUrdfFile(path, "base_link", "tool0");
      FAIL("no error");
    } catch (const avt::ConfigError& e) {
      CHECK(Has(e.what(), path));
      CHECK((Has(e.what(), "found a folder") || Has(e.what(), "found a character device")));
    }
  }
}

TEST_CASE("broken XML") {
  const std::string text = Kr6Text();
  CHECK(Has(LoadError("truncated.urdf", text.substr(0, text.size() / 2)), "not a valid URDF"));
  CHECK(Has(LoadError("empty.urdf", ""), "empty"));
  CHECK(Has(LoadError("not_xml.urdf", "robot: kr6\n"), "not a valid URDF"));
}

TEST_CASE("a missing joint") {
  // without joint a4, link_4 and everything after it hang in the air
  const std::string text = Cut(Kr6Text(), "<joint name=\"a4\"", "</joint>");
  const std::string message = LoadError("missing_joint.urdf", text);
  CHECK((Has(message, "link_4") || Has(message, "root")));
}

TEST_CASE("a joint that names a link that does not exist") {
  const std::string text = Replace(Kr6Text(), "<parent link=\"link_4\"/>", "<parent link=\"link_four\"/>");
  CHECK(Has(LoadError("dangling_joint.urdf", text), "link_four"));
}

TEST_CASE("a kinematic loop") {
  // a second joint makes link_2 the child of link_6 as well
  const std::string text = Replace(Kr6Text(), "</robot>",
                                   "<joint name=\"closing\" type=\"fixed\"><parent link=\"link_6\"/>"
                                   "<child link=\"link_2\"/></joint></robot>");
  const std::string message = LoadError("loop.urdf", text);
  CHECK(Has(message, "loop"));
  CHECK(Has(message, "link_2"));
}

TEST_CASE("a chain shorter than asked") {
  const std::string message = LoadError("short.urdf", Kr6Text(), "link_5", 6);
  CHECK(Has(message, "5 moving joints"));
  CHECK(Has(message, "6 were asked"));
}

TEST_CASE("a tip or base link that is not in the URDF, or not below the base") {
  CHECK(Has(LoadError("no_tip.urdf", Kr6Text(), "spindle"), "no link named 'spindle'"));
  const auto dir = avt::test::ScratchDir("bad_urdf_base");
  const auto file = dir / "upside_down.urdf";
  std::ofstream(file) << Kr6Text();
  try {
    Chain::FromUrdfFile(file, "link_3", "link_1");
    FAIL("no error");
  } catch (const avt::ConfigError& e) {
    CHECK(Has(e.what(), "not below base link 'link_3'"));
  }
}

TEST_CASE("joints a serial chain cannot use, or without the limits the controller needs") {
  CHECK(Has(LoadError("floating.urdf", Replace(Kr6Text(), "name=\"a3\" type=\"revolute\"",
                                               "name=\"a3\" type=\"floating\"")),
            "floating"));
  CHECK(Has(LoadError("no_speed.urdf", Replace(Kr6Text(), "velocity=\"6.771877\"", "velocity=\"0\"")),
            "joint 'a5'"));
  const std::string message = LoadError(
      "inverted_limits.urdf", Replace(Kr6Text(), "lower=\"-2.094395\" upper=\"2.722714\"",
                                      "lower=\"2.722714\" upper=\"-2.094395\""));
  CHECK(Has(message, "joint 'a3'"));
  CHECK(Has(message, "lower < upper"));
  CHECK(Has(LoadError("zero_axis.urdf", Replace(Kr6Text(), "<axis xyz=\"-1 0 0\"/>", "<axis xyz=\"0 0 0\"/>")),
            "axis"));
  CHECK(Has(LoadError("nan_origin.urdf", Replace(Kr6Text(), "xyz=\"0.455 0 0\"", "xyz=\"nan 0 0\"")),
            "a3"));
}

TEST_CASE("a URDF ending in a truncated UTF-8 character is refused before TinyXML reads past it (a fuzz finding)") {
  // tests/fuzz/fuzz_urdf found it: TinyXML 2.6.2 skips a 4-byte lead byte's length past the NUL
  const auto file = avt::test::TestDataDir() / "kinematics/data/hostile/tinyxml_utf8_overflow.urdf";
  try {
    Chain::FromUrdfFile(file, "base_link", "tool0");
    FAIL("no error");
  } catch (const avt::ConfigError& e) {
    CHECK(Has(e.what(), "not valid UTF-8"));
  }
  CHECK(avt::IsValidUtf8("plain ascii <robot/>"));
  CHECK(avt::IsValidUtf8("caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"));
  size_t at = 0;
  CHECK_FALSE(avt::IsValidUtf8("abc\xf1", &at));
  CHECK(at == 3);
  CHECK_FALSE(avt::IsValidUtf8("\xc0\xaf"));          // overlong
  CHECK_FALSE(avt::IsValidUtf8("\xed\xa0\x80"));      // a surrogate
  CHECK_FALSE(avt::IsValidUtf8("\xff"));
}
