#include "avt/base/input_file.h"

#include <cstdio>
#include <memory>
#include <system_error>

#include "avt/base/error.h"

namespace avt {

namespace {

std::string Mib(uint64_t bytes) {
  char text[32];
  std::snprintf(text, sizeof text, "%.0f MiB", static_cast<double>(bytes) / (1024.0 * 1024.0));
  return text;
}

}  // namespace

uint64_t CheckInputFile(const std::filesystem::path& file, const InputKind& kind, const std::string& key) {
  const std::string& native = file.native();
  if (native.find('\0') != std::string::npos) {
    throw ConfigError(Excerpt(native), key, std::string("the path of ") + kind.what + " contains a NUL character");
  }
  if (native.empty()) throw ConfigError("", key, std::string("the path of ") + kind.what + " is empty");
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status)) {
    throw ConfigError(file.string(), key, std::string(kind.what) + " that does not exist");
  }
  const char* other = nullptr;
  switch (status.type()) {
    case std::filesystem::file_type::regular: break;
    case std::filesystem::file_type::directory: other = "a folder"; break;
    case std::filesystem::file_type::character: other = "a character device"; break;
    case std::filesystem::file_type::block: other = "a block device"; break;
    case std::filesystem::file_type::fifo: other = "a FIFO"; break;
    case std::filesystem::file_type::socket: other = "a socket"; break;
    default: other = "not a regular file"; break;
  }
  if (other) throw ConfigError(file.string(), key, std::string("expected ") + kind.what + ", found " + other);
  const uint64_t size = std::filesystem::file_size(file, ec);
  if (ec) throw ConfigError(file.string(), key, "cannot read its size: " + ec.message());
  if (size > kind.max_bytes) {
    throw ConfigError(file.string(), key, std::string(kind.what) + " of " + std::to_string(size) +
                                              " bytes: more than the " + Mib(kind.max_bytes) + " one may be");
  }
  return size;
}

std::string ReadInputFile(const std::filesystem::path& file, const InputKind& kind, const std::string& key) {
  const uint64_t size = CheckInputFile(file, kind, key);
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> in(std::fopen(file.c_str(), "rb"), &std::fclose);
  if (!in) throw ConfigError(file.string(), key, "cannot open the file");
  std::string text;
  text.reserve(static_cast<size_t>(size));
  char buffer[65536];
  for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, in.get())) > 0;) {
    if (text.size() + n > kind.max_bytes) {
      throw ConfigError(file.string(), key, std::string(kind.what) + " larger than " + Mib(kind.max_bytes) +
                                                " (it grew while being read)");
    }
    text.append(buffer, n);
  }
  if (std::ferror(in.get())) throw ConfigError(file.string(), key, "cannot read the file");
  return text;
}

std::string Excerpt(std::string_view text, size_t max) {
  std::string out;
  for (size_t i = 0; i < text.size() && i < max; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    out += (c < 0x20 || c == 0x7f) ? '?' : static_cast<char>(c);
  }
  if (text.size() > max) out += "... (" + std::to_string(text.size()) + " bytes)";
  return out;
}

}  // namespace avt
