#include "avt/base/error.h"

#include <utility>

#include "avt/base/input_file.h"

namespace avt {

// A message echoes outside input (a value, a key, a path): each part is kept short and printable
// (a 5 MB value was echoed whole before).
std::string FormatConfigError(const std::string& file, const std::string& field,
                              const std::string& reason, int line) {
  std::string message = "[avteleop] ";
  if (!file.empty()) {
    message += Excerpt(file, 300);
    if (line > 0) message += ":" + std::to_string(line);
    message += ": ";
  }
  if (!field.empty()) message += Excerpt(field, 200) + ": ";
  message += Excerpt(reason, 2000);
  return message;
}

ConfigError::ConfigError(std::string file, std::string field, std::string reason, int line)
    : std::runtime_error(FormatConfigError(file, field, reason, line)),
      file_(std::move(file)),
      field_(std::move(field)),
      reason_(std::move(reason)),
      line_(line) {}

}  // namespace avt
