// libFuzzer target: the RSI telegrams as they come off the network (the controller's <Rob> to the
// plugin, the PC's <Sen> to the simulator). What parses must format and parse back to the same
// IPOC (a property: a violation aborts, a finding).
#include <cstdint>
#include <cstdlib>

#include "avt/kuka/rsi_telegram.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const char* text = reinterpret_cast<const char*>(data);
  char buffer[avt::kuka::kMaxTelegramBytes];
  avt::kuka::RobotTelegram rob;
  if (avt::kuka::ParseRobotTelegram(text, size, &rob) == avt::kuka::TelegramError::kNone) {
    const size_t n = avt::kuka::FormatRobotTelegram(rob, buffer, sizeof buffer);
    avt::kuka::RobotTelegram back;
    if (n > 0 && (avt::kuka::ParseRobotTelegram(buffer, n, &back) != avt::kuka::TelegramError::kNone || back.ipoc != rob.ipoc)) {
      std::abort();
    }
  }
  avt::kuka::SensorTelegram sen;
  if (avt::kuka::ParseSensorTelegram(text, size, &sen) == avt::kuka::TelegramError::kNone) {
    const size_t n = avt::kuka::FormatSensorTelegram(sen, "avteleop", buffer, sizeof buffer);
    avt::kuka::SensorTelegram back;
    if (n > 0 && (avt::kuka::ParseSensorTelegram(buffer, n, &back) != avt::kuka::TelegramError::kNone || back.ipoc != sen.ipoc ||
                  back.stop != sen.stop)) {
      std::abort();
    }
  }
  return 0;
}
