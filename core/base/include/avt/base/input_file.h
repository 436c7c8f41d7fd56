// The one guard in front of every reader of outside input (cell configs, scenarios, URDFs, meshes,
// PCD files, logs, plugin parameter files): the path names a regular file — not a folder, a device
// (/dev/zero, /dev/urandom), a FIFO or a socket — with no NUL in it, no larger than the cap of its
// kind; only then does a parser see it. Every refusal is an avt::ConfigError naming the file, the
// key that named it (when known) and the limit.
//
// The caps are far above any real input of the kind and far below what would exhaust memory:
// a 4 MiB cell config is already absurd; the largest shipped mesh is 1.5 MiB, a 2 M-triangle
// binary STL is ~100 MB; a 640x480 ASCII PCD ~10 MB.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace avt {

struct InputKind {
  const char* what;    // "a cell or scenario file", ... (for messages)
  uint64_t max_bytes;  // larger files are refused
};

inline constexpr InputKind kConfigInput{"a configuration file", uint64_t{4} << 20};
inline constexpr InputKind kUrdfInput{"a URDF", uint64_t{32} << 20};
inline constexpr InputKind kMeshInput{"a mesh", uint64_t{512} << 20};
inline constexpr InputKind kPcdInput{"a PCD file", uint64_t{1} << 30};
inline constexpr InputKind kLogInput{"a run's log", uint64_t{2} << 30};

// Throws avt::ConfigError(file, key, reason) unless `file` is a regular file within the cap.
// Returns its size.
uint64_t CheckInputFile(const std::filesystem::path& file, const InputKind& kind, const std::string& key = "");

// CheckInputFile, then the whole file (a file that grows past the cap while it is read is refused
// too: at most max_bytes + 1 bytes are ever read).
std::string ReadInputFile(const std::filesystem::path& file, const InputKind& kind, const std::string& key = "");

// Whether `text` is well-formed UTF-8 (RFC 3629: no truncated or overlong sequence, no surrogate,
// nothing above U+10FFFF); `bad_at`: the offset of the first bad byte. XML readers trust it:
// TinyXML 2.6 (urdfdom's parser) skips a multi-byte character's length past the end of its buffer
// on a lead byte at the end of the text (found by tests/fuzz/fuzz_urdf: a heap overflow).
bool IsValidUtf8(std::string_view text, size_t* bad_at = nullptr);

// A printable excerpt of `text` for an error message: at most `max` characters, control characters
// shown as '?', "... (N bytes)" when cut.
std::string Excerpt(std::string_view text, size_t max = 60);

}  // namespace avt
