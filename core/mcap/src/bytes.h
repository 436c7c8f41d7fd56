// Little-endian byte building and bounded reading: MCAP's records and CDR's payloads.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace avt::mcap::detail {

struct Bytes {
  std::vector<uint8_t> b;
  void U8(uint8_t v) { b.push_back(v); }
  void U16(uint16_t v) { Raw(&v, 2); }
  void U32(uint32_t v) { Raw(&v, 4); }
  void U64(uint64_t v) { Raw(&v, 8); }
  void Raw(const void* p, size_t n) {
    const auto* c = static_cast<const uint8_t*>(p);
    b.insert(b.end(), c, c + n);  // the host is little-endian (static_assert in mcap.cpp)
  }
  void Str(const std::string& s) {
    U32(static_cast<uint32_t>(s.size()));
    Raw(s.data(), s.size());
  }
  size_t size() const { return b.size(); }
  void PatchU64(size_t at, uint64_t v) { std::memcpy(b.data() + at, &v, 8); }
  void PatchU32(size_t at, uint32_t v) { std::memcpy(b.data() + at, &v, 4); }
};

// A record: opcode, u64 length, content
inline std::vector<uint8_t> Record(uint8_t opcode, const Bytes& content) {
  Bytes r;
  r.U8(opcode);
  r.U64(content.size());
  r.Raw(content.b.data(), content.size());
  return std::move(r.b);
}

// Reads from [data, data + size): every read checked; after a failed read ok() is false and every
// later read gives zeros.
class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : p_(data), end_(data + size) {}
  bool ok() const { return ok_; }
  size_t left() const { return static_cast<size_t>(end_ - p_); }
  const uint8_t* here() const { return p_; }
  bool Take(void* out, size_t n) {
    if (!ok_ || left() < n) {
      ok_ = false;
      std::memset(out, 0, n);
      return false;
    }
    std::memcpy(out, p_, n);
    p_ += n;
    return true;
  }
  uint8_t U8() { uint8_t v; Take(&v, 1); return v; }
  uint16_t U16() { uint16_t v; Take(&v, 2); return v; }
  uint32_t U32() { uint32_t v; Take(&v, 4); return v; }
  uint64_t U64() { uint64_t v; Take(&v, 8); return v; }
  std::string Str() {
    const uint32_t n = U32();
    if (!ok_ || left() < n) { ok_ = false; return {}; }
    std::string s(reinterpret_cast<const char*>(p_), n);
    p_ += n;
    return s;
  }
  bool Skip(size_t n) {
    if (!ok_ || left() < n) { ok_ = false; return false; }
    p_ += n;
    return true;
  }
  // What was read does not make sense (a nested length beyond its record): every later read fails.
  void Fail() { ok_ = false; }

 private:
  const uint8_t* p_;
  const uint8_t* end_;
  bool ok_ = true;
};

}  // namespace avt::mcap::detail
