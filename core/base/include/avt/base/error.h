// Errors raised while configuring avteleop (loading a URDF, a cell config, a mesh, a plugin).
//
// Configuration errors are exceptions and carry enough to act on them without a debugger: the
// file, the field (a TOML key path, a URDF joint or link, a plugin id), the line where the parser
// knows it, and the reason. Real-time paths never throw; they return the status codes of their
// own module.
#pragma once

#include <stdexcept>
#include <string>

namespace avt {

class ConfigError : public std::runtime_error {
 public:
  // `line` is 1-based; 0 means the line is not known.
  ConfigError(std::string file, std::string field, std::string reason, int line = 0);

  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& reason() const { return reason_; }
  int line() const { return line_; }

 private:
  std::string file_;
  std::string field_;
  std::string reason_;
  int line_;
};

// Formats the message of a ConfigError: "[avteleop] FILE:LINE: FIELD: REASON", leaving out the
// parts that are empty.
std::string FormatConfigError(const std::string& file, const std::string& field,
                              const std::string& reason, int line);

}  // namespace avt
