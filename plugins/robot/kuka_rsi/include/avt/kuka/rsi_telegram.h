// KUKA RobotSensorInterface (RSI) telegrams: what the robot controller sends every interpolation
// cycle (`<Rob>`) and what the external PC answers (`<Sen>`), as configured by the Ethernet
// configuration this plugin ships (robot/avteleop_rsi_ethernet.xml).
//
// The parsers are for datagrams from a network: bounded (at most kMaxTelegramBytes, one level of
// elements below the root, each element and attribute named once), allocation-free, and strict
// about what the robot moves on (IPOC, six finite axis values) while skipping elements they do not
// know (a controller configured to send more). Every refusal has a reason (TelegramError).
#pragma once

#include <cstddef>
#include <cstdint>

namespace avt::kuka {

constexpr int kAxes = 6;                    // A1..A6; external axes E1..E6 are not used
constexpr size_t kMaxTelegramBytes = 2048;  // larger datagrams are refused unread

// The controller's telegram (`SEND` of the Ethernet configuration).
struct RobotTelegram {
  uint64_t ipoc = 0;                 // <IPOC>: the controller's cycle stamp, echoed in the answer
  double actual_deg[kAxes] = {};     // <AIPos A1..A6>: measured axis positions, degrees
  double setpoint_deg[kAxes] = {};   // <ASPos A1..A6>: the controller's axis setpoints, degrees
  bool has_setpoint = false;
  int64_t late = -1;                 // <Delay D>: answers the controller counted late (-1: not sent)
};

// The external PC's answer (`RECEIVE` of the Ethernet configuration).
struct SensorTelegram {
  uint64_t ipoc = 0;
  double correction_deg[kAxes] = {};  // <AK A1..A6>: axis corrections, degrees (RSI_ON #ABSOLUTE:
                                      // the offset from the axis position at RSI_ON)
  bool stop = false;                  // <Stop>: 1 asks RSI to stop the robot
};

enum class TelegramError : uint8_t {
  kNone = 0,
  kEmpty,           // no bytes
  kTooLong,         // more than kMaxTelegramBytes
  kNotText,         // a byte that is not printable ASCII, tab, CR or LF
  kNoRoot,          // not an element where the root should start
  kWrongRoot,       // the root is not <Rob> (or <Sen>)
  kMalformed,       // the markup does not parse (an unclosed tag, a stray character, ...)
  kTooDeep,         // an element inside an element below the root
  kDuplicate,       // an element or attribute given twice
  kBadNumber,       // a value that is not a number (or not an integer where one is needed)
  kNotFinite,       // nan or inf
  kMissingIpoc,     // no <IPOC>
  kMissingAxes,     // <AIPos> (or <AK>) missing or without all of A1..A6
  kTrailing,        // bytes after the root element
};
const char* ToString(TelegramError error);

TelegramError ParseRobotTelegram(const char* data, size_t size, RobotTelegram* out);
TelegramError ParseSensorTelegram(const char* data, size_t size, SensorTelegram* out);

// Write a telegram into out[0..capacity); returns its length, 0 when it does not fit.
// Values with 4 decimals (RSI's default precision for DOUBLE elements).
size_t FormatRobotTelegram(const RobotTelegram& telegram, char* out, size_t capacity);
size_t FormatSensorTelegram(const SensorTelegram& telegram, const char* type, char* out, size_t capacity);

// Joint conventions in one place: a KUKA axis angle (degrees, the controller's sign) and the
// URDF joint (rad): q = sign * a * pi/180 + offset. The shipped KR6 R900 sixx URDF follows KUKA's
// conventions (sign +1, offset 0 on every axis); another robot description may not.
struct JointConvention {
  double sign[kAxes] = {1, 1, 1, 1, 1, 1};
  double offset_rad[kAxes] = {};
  double ToUrdf(int axis, double kuka_deg) const;
  double ToKuka(int axis, double urdf_rad) const;
};

}  // namespace avt::kuka
