#include "avt/base/error.h"

#include <utility>

namespace avt {

std::string FormatConfigError(const std::string& file, const std::string& field,
                              const std::string& reason, int line) {
  std::string message = "[avteleop] ";
  if (!file.empty()) {
    message += file;
    if (line > 0) message += ":" + std::to_string(line);
    message += ": ";
  }
  if (!field.empty()) message += field + ": ";
  message += reason;
  return message;
}

ConfigError::ConfigError(std::string file, std::string field, std::string reason, int line)
    : std::runtime_error(FormatConfigError(file, field, reason, line)),
      file_(std::move(file)),
      field_(std::move(field)),
      reason_(std::move(reason)),
      line_(line) {}

}  // namespace avt
