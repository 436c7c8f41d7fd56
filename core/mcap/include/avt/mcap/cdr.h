// CDR (XCDR1, little-endian), as ROS 2 puts messages on DDS and in its MCAP bags: a 4-byte
// encapsulation header (00 01 00 00), then each primitive aligned to its size from the payload's
// start; strings and sequences with a u32 count (a string's counts its terminating NUL); fixed
// arrays without one.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace avt::mcap {

class CdrWriter {
 public:
  CdrWriter() { Reset(); }
  void Reset() {
    b_.assign({0x00, 0x01, 0x00, 0x00});
  }
  void U8(uint8_t v) { b_.push_back(v); }
  void Bool(bool v) { U8(v ? 1 : 0); }
  void U32(uint32_t v) { Put(&v, 4); }
  void U64(uint64_t v) { Put(&v, 8); }
  void I32(int32_t v) { Put(&v, 4); }
  void F32(float v) { Put(&v, 4); }
  void F64(double v) { Put(&v, 8); }
  void String(const char* s) {
    const size_t n = std::strlen(s);
    U32(static_cast<uint32_t>(n + 1));
    b_.insert(b_.end(), s, s + n + 1);
  }
  void String(const std::string& s) { String(s.c_str()); }
  void F64Array(const double* v, size_t n) {
    for (size_t i = 0; i < n; ++i) F64(v[i]);
  }
  void F64Sequence(const double* v, size_t n) {
    U32(static_cast<uint32_t>(n));
    F64Array(v, n);
  }
  // builtin_interfaces/Time from seconds
  void Time(double seconds) {
    const double s = seconds < 0 ? 0.0 : seconds;
    const auto sec = static_cast<int32_t>(s);
    I32(sec);
    U32(static_cast<uint32_t>((s - sec) * 1e9));
  }
  // bytes as they are (a uint8[] after its count)
  void Raw(const void* p, size_t n) {
    const auto* c = static_cast<const uint8_t*>(p);
    b_.insert(b_.end(), c, c + n);
  }
  const std::vector<uint8_t>& bytes() const { return b_; }

 private:
  void Put(const void* p, size_t n) {
    while ((b_.size() - 4) % n) b_.push_back(0);
    const auto* c = static_cast<const uint8_t*>(p);
    b_.insert(b_.end(), c, c + n);
  }
  std::vector<uint8_t> b_;
};

// Bounded: a read past the end sets !ok() and gives zeros; sequences and strings are limited to
// what the payload can hold.
class CdrReader {
 public:
  CdrReader(const uint8_t* data, size_t size) : d_(data), n_(size) {
    ok_ = size >= 4 && data[0] == 0x00 && data[1] == 0x01;  // CDR_LE
    at_ = 4;
  }
  bool ok() const { return ok_; }
  bool AtEnd() const { return at_ >= n_; }  // every byte read (a message of an older, shorter type)
  uint8_t U8() { uint8_t v = 0; Get(&v, 1); return v; }
  bool Bool() { return U8() != 0; }
  uint32_t U32() { uint32_t v = 0; Get(&v, 4); return v; }
  uint64_t U64() { uint64_t v = 0; Get(&v, 8); return v; }
  int32_t I32() { int32_t v = 0; Get(&v, 4); return v; }
  double F64() { double v = 0; Get(&v, 8); return v; }
  std::string String() {
    const uint32_t n = U32();
    if (!ok_ || n == 0 || n > n_ - at_) { ok_ = false; return {}; }
    std::string s(reinterpret_cast<const char*>(d_ + at_), n - 1);
    at_ += n;
    return s;
  }
  void F64Array(double* out, size_t n) {
    for (size_t i = 0; i < n; ++i) out[i] = F64();
  }
  std::vector<double> F64Sequence(size_t max) {
    const uint32_t n = U32();
    if (!ok_ || n > max || n > (n_ - at_) / 8 + 1) { ok_ = false; return {}; }
    std::vector<double> v(n);
    F64Array(v.data(), n);
    return v;
  }
  // n bytes as they are (octets: no alignment)
  void Raw(void* out, size_t n) {
    if (!ok_ || at_ > n_ || n > n_ - at_) {
      ok_ = false;
      std::memset(out, 0, n);
      return;
    }
    std::memcpy(out, d_ + at_, n);
    at_ += n;
  }
  double Time() {
    const int32_t s = I32();
    const uint32_t ns = U32();
    return s + 1e-9 * ns;
  }

 private:
  void Get(void* out, size_t n) {  // a primitive of n bytes, aligned to n from the encapsulation's end
    while (ok_ && (at_ - 4) % n) ++at_;
    Raw(out, n);
  }
  const uint8_t* d_;
  size_t n_;
  size_t at_ = 0;
  bool ok_ = false;
};

}  // namespace avt::mcap
