#include "avt/base/input_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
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
  if (!in) throw ConfigError(file.string(), key, std::string("cannot open the file: ") + std::strerror(errno));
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

bool IsValidUtf8(std::string_view text, size_t* bad_at) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    size_t length = 0;
    uint32_t min = 0, code = 0;
    if (c < 0x80) {
      ++i;
      continue;
    } else if ((c & 0xE0) == 0xC0) {
      length = 2, min = 0x80, code = c & 0x1F;
    } else if ((c & 0xF0) == 0xE0) {
      length = 3, min = 0x800, code = c & 0x0F;
    } else if ((c & 0xF8) == 0xF0) {
      length = 4, min = 0x10000, code = c & 0x07;
    } else {
      if (bad_at) *bad_at = i;
      return false;
    }
    if (i + length > n) {
      if (bad_at) *bad_at = i;
      return false;
    }
    for (size_t k = 1; k < length; ++k) {
      if ((p[i + k] & 0xC0) != 0x80) {
        if (bad_at) *bad_at = i;
        return false;
      }
      code = (code << 6) | (p[i + k] & 0x3F);
    }
    if (code < min || code > 0x10FFFF || (code >= 0xD800 && code <= 0xDFFF)) {
      if (bad_at) *bad_at = i;
      return false;
    }
    i += length;
  }
  return true;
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
