// The RSI telegrams: what a controller sends parses to its values, every malformed datagram gets
// its reason, answers round-trip, and the joint conventions live in one place.
#include <cmath>
#include <cstring>
#include <string>

#include <doctest/doctest.h>

#include "avt/kuka/rsi_telegram.h"

using namespace avt::kuka;

namespace {

// A telegram as a KR C4 sends it with the shipped Ethernet configuration (RIst and RSol are sent
// too and are not used)
const char* kRob =
    "<Rob Type=\"KUKA\">\r\n"
    "<RIst X=\"445.0000\" Y=\"0.0000\" Z=\"890.0000\" A=\"0.0000\" B=\"90.0000\" C=\"0.0000\" />\r\n"
    "<RSol X=\"445.0000\" Y=\"0.0000\" Z=\"890.0000\" A=\"0.0000\" B=\"90.0000\" C=\"0.0000\" />\r\n"
    "<AIPos A1=\"0.0000\" A2=\"-90.0000\" A3=\"90.0000\" A4=\"0.0000\" A5=\"90.0000\" A6=\"-12.5000\" />\r\n"
    "<ASPos A1=\"0.0010\" A2=\"-90.0000\" A3=\"90.0000\" A4=\"0.0000\" A5=\"90.0000\" A6=\"-12.5000\" />\r\n"
    "<Delay D=\"3\" />\r\n"
    "<IPOC>4208974</IPOC>\r\n"
    "</Rob>\r\n";

TelegramError Parse(const std::string& text, RobotTelegram* t = nullptr) {
  RobotTelegram local;
  return ParseRobotTelegram(text.data(), text.size(), t ? t : &local);
}

std::string Replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("a controller's telegram parses to its values") {
  RobotTelegram t;
  REQUIRE(Parse(kRob, &t) == TelegramError::kNone);
  CHECK(t.ipoc == 4208974u);
  CHECK(t.actual_deg[1] == -90.0);
  CHECK(t.actual_deg[5] == -12.5);
  CHECK(t.has_setpoint);
  CHECK(t.setpoint_deg[0] == doctest::Approx(0.001));
  CHECK(t.late == 3);
  // a declaration, single quotes, attributes in another order, unknown elements: all fine
  REQUIRE(Parse("<?xml version=\"1.0\"?><Rob Type='KUKA'><Tech C11='1'/><AIPos A6='6' A5='5' A4='4' A3='3' A2='2' "
                "A1='1'/><IPOC> 12 </IPOC></Rob>",
                &t) == TelegramError::kNone);
  CHECK(t.actual_deg[0] == 1.0);
  CHECK(t.actual_deg[5] == 6.0);
  CHECK(t.ipoc == 12u);
  CHECK_FALSE(t.has_setpoint);
  CHECK(t.late == -1);
}

TEST_CASE("every malformed telegram is refused with its reason") {
  const std::string rob = kRob;
  CHECK(Parse("") == TelegramError::kEmpty);
  CHECK(Parse(std::string(kMaxTelegramBytes + 1, ' ')) == TelegramError::kTooLong);
  CHECK(Parse(Replace(rob, "KUKA", std::string("KU\0A", 4))) == TelegramError::kNotText);
  CHECK(Parse(Replace(rob, "KUKA", "KU\xc3\xa4")) == TelegramError::kNotText);
  CHECK(Parse("hello") == TelegramError::kNoRoot);
  CHECK(Parse(Replace(Replace(rob, "<Rob", "<Sen"), "</Rob>", "</Sen>")) == TelegramError::kWrongRoot);
  CHECK(Parse(rob.substr(0, rob.size() / 2)) == TelegramError::kMalformed);  // cut short
  CHECK(Parse(Replace(rob, "</Rob>", "")) == TelegramError::kMalformed);
  CHECK(Parse(Replace(rob, "A1=\"0.0000\"", "A1=0.0000")) == TelegramError::kMalformed);
  CHECK(Parse(Replace(rob, "A1=\"0.0000\"", "A1=\"0.0000\"A7=\"1\"")) == TelegramError::kMalformed);
  CHECK(Parse(Replace(rob, "<IPOC>4208974</IPOC>", "<IPOC><X>1</X></IPOC>")) == TelegramError::kTooDeep);
  CHECK(Parse(Replace(rob, "<Delay D=\"3\" />", "<IPOC>1</IPOC>")) == TelegramError::kDuplicate);
  CHECK(Parse(Replace(rob, "A2=\"-90.0000\" A3", "A2=\"-90.0000\" A2=\"1\" A3")) == TelegramError::kDuplicate);
  CHECK(Parse(Replace(rob, "A3=\"90.0000\"", "A3=\"ninety\"")) == TelegramError::kBadNumber);
  CHECK(Parse(Replace(rob, "A3=\"90.0000\"", "A3=\"90.0000x\"")) == TelegramError::kBadNumber);
  CHECK(Parse(Replace(rob, "A3=\"90.0000\"", "A3=\"\"")) == TelegramError::kBadNumber);
  CHECK(Parse(Replace(rob, "A3=\"90.0000\"", "A3=\"nan\"")) == TelegramError::kNotFinite);
  CHECK(Parse(Replace(rob, "A3=\"90.0000\"", "A3=\"1e999\"")) == TelegramError::kBadNumber);
  CHECK(Parse(Replace(rob, "4208974", "-4")) == TelegramError::kBadNumber);
  CHECK(Parse(Replace(rob, "4208974", "99999999999999999999999")) == TelegramError::kBadNumber);
  CHECK(Parse(Replace(rob, "D=\"3\"", "D=\"-3\"")) == TelegramError::kBadNumber);
  CHECK(Parse(Replace(rob, "<IPOC>4208974</IPOC>", "")) == TelegramError::kMissingIpoc);
  CHECK(Parse(Replace(rob, " A6=\"-12.5000\" />\r\n<ASPos", " />\r\n<ASPos")) == TelegramError::kMissingAxes);
  CHECK(Parse(rob + "<Rob/>") == TelegramError::kTrailing);
  // a reason for each, in words
  CHECK(std::string(ToString(TelegramError::kMissingAxes)) == "axes A1..A6 missing");
}

TEST_CASE("answers round-trip, and a telegram that does not fit is not written") {
  SensorTelegram a;
  a.ipoc = 18446744073709551615ull;
  for (int i = 0; i < kAxes; ++i) a.correction_deg[i] = -1.23456 * (i + 1);
  a.stop = true;
  char buffer[512];
  const size_t n = FormatSensorTelegram(a, "avteleop", buffer, sizeof buffer);
  REQUIRE(n > 0);
  SensorTelegram b;
  REQUIRE(ParseSensorTelegram(buffer, n, &b) == TelegramError::kNone);
  CHECK(b.ipoc == a.ipoc);
  CHECK(b.stop);
  for (int i = 0; i < kAxes; ++i) CHECK(b.correction_deg[i] == doctest::Approx(a.correction_deg[i]).epsilon(1e-4));
  CHECK(std::string(buffer, n).find("<Sen Type=\"avteleop\"><AK A1=\"-1.2346\"") == 0);
  CHECK(FormatSensorTelegram(a, "avteleop", buffer, 40) == 0);

  RobotTelegram r;
  r.ipoc = 77;
  r.actual_deg[2] = 90.0;
  r.late = 0;
  const size_t m = FormatRobotTelegram(r, buffer, sizeof buffer);
  RobotTelegram back;
  REQUIRE(ParseRobotTelegram(buffer, m, &back) == TelegramError::kNone);
  CHECK(back.ipoc == 77u);
  CHECK(back.actual_deg[2] == 90.0);
  CHECK(back.late == 0);
  // <Stop> other than 0 or 1 is refused
  const char* bad = "<Sen Type=\"x\"><AK A1=\"0\" A2=\"0\" A3=\"0\" A4=\"0\" A5=\"0\" A6=\"0\" /><Stop>2</Stop><IPOC>1</IPOC></Sen>";
  CHECK(ParseSensorTelegram(bad, std::strlen(bad), &b) == TelegramError::kBadNumber);
}

TEST_CASE("joint conventions: KUKA degrees and the URDF's radians in one place") {
  JointConvention same;  // the shipped KR6 URDF: KUKA's own signs and zeros
  CHECK(same.ToUrdf(1, -90.0) == doctest::Approx(-M_PI / 2));
  CHECK(same.ToKuka(2, M_PI / 2) == doctest::Approx(90.0));
  JointConvention other;  // a description whose A1 turns the other way and whose A3 zero is 90 deg off
  other.sign[0] = -1.0;
  other.offset_rad[2] = -M_PI / 2;
  CHECK(other.ToUrdf(0, 30.0) == doctest::Approx(-M_PI / 6));
  CHECK(other.ToUrdf(2, 90.0) == doctest::Approx(0.0));
  for (int axis = 0; axis < kAxes; ++axis) {
    for (double deg : {-170.0, -1.5, 0.0, 33.3, 185.0}) CHECK(other.ToKuka(axis, other.ToUrdf(axis, deg)) == doctest::Approx(deg));
  }
}
