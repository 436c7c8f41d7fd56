#include "avt/kuka/rsi_telegram.h"

#include <charconv>
#include <cmath>
#include <cstring>
#include <string_view>

namespace avt::kuka {

namespace {

constexpr int kMaxAttributes = 16;

struct Attribute {
  std::string_view name, value;
};

struct Tag {
  std::string_view name;
  Attribute attributes[kMaxAttributes];
  int count = 0;
  bool self_closing = false;
};

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
bool IsNameChar(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '.' ||
         c == '-' || c == ':';
}

class Cursor {
 public:
  Cursor(const char* data, size_t size) : p_(data), end_(data + size) {}
  bool done() const { return p_ == end_; }
  char peek(size_t ahead = 0) const { return p_ + ahead < end_ ? p_[ahead] : '\0'; }
  void SkipSpace() {
    while (p_ < end_ && IsSpace(*p_)) ++p_;
  }
  bool Take(char c) {
    if (p_ < end_ && *p_ == c) {
      ++p_;
      return true;
    }
    return false;
  }
  bool Name(std::string_view* name) {
    const char* start = p_;
    while (p_ < end_ && IsNameChar(*p_)) ++p_;
    *name = std::string_view(start, static_cast<size_t>(p_ - start));
    return p_ > start;
  }
  // up to (not including) the next c; false when there is none
  bool Until(char c, std::string_view* text) {
    const char* start = p_;
    while (p_ < end_ && *p_ != c) ++p_;
    if (p_ == end_) return false;
    *text = std::string_view(start, static_cast<size_t>(p_ - start));
    return true;
  }
  // skips "<?xml ...?>"
  bool SkipDeclaration() {
    if (!(peek() == '<' && peek(1) == '?')) return true;
    while (p_ + 1 < end_ && !(p_[0] == '?' && p_[1] == '>')) ++p_;
    if (p_ + 1 >= end_) return false;
    p_ += 2;
    return true;
  }

 private:
  const char* p_;
  const char* end_;
};

// At '<': <Name a="v" b='w'> or <Name .../>
TelegramError OpenTag(Cursor& c, Tag* tag) {
  if (!c.Take('<')) return TelegramError::kMalformed;
  if (!c.Name(&tag->name)) return TelegramError::kMalformed;
  tag->count = 0;
  tag->self_closing = false;
  for (;;) {
    const bool spaced = IsSpace(c.peek());
    c.SkipSpace();
    if (c.Take('>')) return TelegramError::kNone;
    if (c.Take('/')) {
      if (!c.Take('>')) return TelegramError::kMalformed;
      tag->self_closing = true;
      return TelegramError::kNone;
    }
    if (!spaced) return TelegramError::kMalformed;
    Attribute a;
    if (!c.Name(&a.name)) return TelegramError::kMalformed;
    c.SkipSpace();
    if (!c.Take('=')) return TelegramError::kMalformed;
    c.SkipSpace();
    const char quote = c.peek();
    if (quote != '"' && quote != '\'') return TelegramError::kMalformed;
    c.Take(quote);
    if (!c.Until(quote, &a.value)) return TelegramError::kMalformed;
    c.Take(quote);
    if (a.value.find('<') != std::string_view::npos) return TelegramError::kMalformed;
    for (int i = 0; i < tag->count; ++i) {
      if (tag->attributes[i].name == a.name) return TelegramError::kDuplicate;
    }
    if (tag->count == kMaxAttributes) return TelegramError::kMalformed;
    tag->attributes[tag->count++] = a;
  }
}

// </Name>
bool CloseTag(Cursor& c, std::string_view name) {
  if (!(c.Take('<') && c.Take('/'))) return false;
  std::string_view closing;
  if (!c.Name(&closing) || closing != name) return false;
  c.SkipSpace();
  return c.Take('>');
}

std::string_view Trim(std::string_view s) {
  while (!s.empty() && IsSpace(s.front())) s.remove_prefix(1);
  while (!s.empty() && IsSpace(s.back())) s.remove_suffix(1);
  return s;
}

TelegramError Number(std::string_view text, double* value) {
  text = Trim(text);
  if (text.empty()) return TelegramError::kBadNumber;
  if (text.front() == '+') text.remove_prefix(1);
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return TelegramError::kBadNumber;
  return std::isfinite(*value) ? TelegramError::kNone : TelegramError::kNotFinite;
}

template <typename Int>
TelegramError Integer(std::string_view text, Int* value) {
  text = Trim(text);
  if (text.empty()) return TelegramError::kBadNumber;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return TelegramError::kBadNumber;
  return TelegramError::kNone;
}

// A1..A6 of a tag, each exactly once (other attributes are skipped)
TelegramError Axes(const Tag& tag, double* axes) {
  unsigned seen = 0;
  for (int i = 0; i < tag.count; ++i) {
    const auto& a = tag.attributes[i];
    if (a.name.size() != 2 || a.name[0] != 'A' || a.name[1] < '1' || a.name[1] > '0' + kAxes) continue;
    const int axis = a.name[1] - '1';
    if (const TelegramError e = Number(a.value, &axes[axis]); e != TelegramError::kNone) return e;
    seen |= 1u << axis;
  }
  return seen == (1u << kAxes) - 1 ? TelegramError::kNone : TelegramError::kMissingAxes;
}

const Attribute* Find(const Tag& tag, std::string_view name) {
  for (int i = 0; i < tag.count; ++i) {
    if (tag.attributes[i].name == name) return &tag.attributes[i];
  }
  return nullptr;
}

// The document: an optional declaration, the root, its children one level deep, nothing after.
// on_child(tag, text) returns an error to stop.
template <typename OnChild>
TelegramError ParseDocument(const char* data, size_t size, std::string_view root, OnChild on_child) {
  if (size == 0) return TelegramError::kEmpty;
  if (size > kMaxTelegramBytes) return TelegramError::kTooLong;
  for (size_t i = 0; i < size; ++i) {
    const auto b = static_cast<unsigned char>(data[i]);
    if (!(b >= 0x20 && b < 0x7f) && b != '\t' && b != '\r' && b != '\n') return TelegramError::kNotText;
  }
  Cursor c(data, size);
  c.SkipSpace();
  if (!c.SkipDeclaration()) return TelegramError::kMalformed;
  c.SkipSpace();
  if (c.peek() != '<') return TelegramError::kNoRoot;
  Tag top;
  if (const TelegramError e = OpenTag(c, &top); e != TelegramError::kNone) return e;
  if (top.name != root) return TelegramError::kWrongRoot;
  if (!top.self_closing) {
    for (;;) {
      c.SkipSpace();
      if (c.peek() == '<' && c.peek(1) == '/') {
        if (!CloseTag(c, root)) return TelegramError::kMalformed;
        break;
      }
      if (c.peek() != '<') return TelegramError::kMalformed;
      Tag child;
      if (const TelegramError e = OpenTag(c, &child); e != TelegramError::kNone) return e;
      std::string_view text;
      if (!child.self_closing) {
        if (!c.Until('<', &text)) return TelegramError::kMalformed;
        if (c.peek(1) != '/') return TelegramError::kTooDeep;
        if (!CloseTag(c, child.name)) return TelegramError::kMalformed;
      }
      if (const TelegramError e = on_child(child, text); e != TelegramError::kNone) return e;
    }
  }
  c.SkipSpace();
  return c.done() ? TelegramError::kNone : TelegramError::kTrailing;
}

char* Append(char* p, char* end, std::string_view s) {
  if (!p || static_cast<size_t>(end - p) < s.size()) return nullptr;
  std::memcpy(p, s.data(), s.size());
  return p + s.size();
}

char* AppendNumber(char* p, char* end, double v) {
  if (!p) return nullptr;
  const auto [ptr, ec] = std::to_chars(p, end, v, std::chars_format::fixed, 4);
  return ec == std::errc() ? ptr : nullptr;
}

char* AppendInteger(char* p, char* end, int64_t v) {
  if (!p) return nullptr;
  const auto [ptr, ec] = std::to_chars(p, end, v);
  return ec == std::errc() ? ptr : nullptr;
}

char* AppendUnsigned(char* p, char* end, uint64_t v) {
  if (!p) return nullptr;
  const auto [ptr, ec] = std::to_chars(p, end, v);
  return ec == std::errc() ? ptr : nullptr;
}

char* AppendAxes(char* p, char* end, std::string_view element, const double* axes) {
  p = Append(p, end, "<");
  p = Append(p, end, element);
  static const char* kNames[kAxes] = {" A1=\"", " A2=\"", " A3=\"", " A4=\"", " A5=\"", " A6=\""};
  for (int i = 0; i < kAxes; ++i) {
    p = Append(p, end, kNames[i]);
    p = AppendNumber(p, end, axes[i]);
    p = Append(p, end, "\"");
  }
  return Append(p, end, " />");
}

}  // namespace

const char* ToString(TelegramError error) {
  switch (error) {
    case TelegramError::kNone: return "ok";
    case TelegramError::kEmpty: return "empty datagram";
    case TelegramError::kTooLong: return "datagram over 2048 bytes";
    case TelegramError::kNotText: return "a byte that is not text";
    case TelegramError::kNoRoot: return "no root element";
    case TelegramError::kWrongRoot: return "wrong root element";
    case TelegramError::kMalformed: return "malformed markup";
    case TelegramError::kTooDeep: return "an element nested too deep";
    case TelegramError::kDuplicate: return "an element or attribute given twice";
    case TelegramError::kBadNumber: return "a value that is not a number";
    case TelegramError::kNotFinite: return "a value that is not finite";
    case TelegramError::kMissingIpoc: return "no IPOC";
    case TelegramError::kMissingAxes: return "axes A1..A6 missing";
    case TelegramError::kTrailing: return "bytes after the root element";
  }
  return "unknown";
}

TelegramError ParseRobotTelegram(const char* data, size_t size, RobotTelegram* out) {
  RobotTelegram t;
  bool ipoc = false, actual = false, delay = false;
  const TelegramError e = ParseDocument(data, size, "Rob", [&](const Tag& tag, std::string_view text) {
    if (tag.name == "IPOC") {
      if (ipoc) return TelegramError::kDuplicate;
      ipoc = true;
      return Integer(text, &t.ipoc);
    }
    if (tag.name == "AIPos") {
      if (actual) return TelegramError::kDuplicate;
      actual = true;
      return Axes(tag, t.actual_deg);
    }
    if (tag.name == "ASPos") {
      if (t.has_setpoint) return TelegramError::kDuplicate;
      t.has_setpoint = true;
      return Axes(tag, t.setpoint_deg);
    }
    if (tag.name == "Delay") {
      if (delay) return TelegramError::kDuplicate;
      delay = true;
      const Attribute* d = Find(tag, "D");
      if (!d) return TelegramError::kBadNumber;
      const TelegramError ie = Integer(d->value, &t.late);
      return ie == TelegramError::kNone && t.late < 0 ? TelegramError::kBadNumber : ie;
    }
    return TelegramError::kNone;  // RIst, RSol, Tech, ...: not used
  });
  if (e != TelegramError::kNone) return e;
  if (!ipoc) return TelegramError::kMissingIpoc;
  if (!actual) return TelegramError::kMissingAxes;
  *out = t;
  return TelegramError::kNone;
}

TelegramError ParseSensorTelegram(const char* data, size_t size, SensorTelegram* out) {
  SensorTelegram t;
  bool ipoc = false, correction = false, stop = false;
  const TelegramError e = ParseDocument(data, size, "Sen", [&](const Tag& tag, std::string_view text) {
    if (tag.name == "IPOC") {
      if (ipoc) return TelegramError::kDuplicate;
      ipoc = true;
      return Integer(text, &t.ipoc);
    }
    if (tag.name == "AK") {
      if (correction) return TelegramError::kDuplicate;
      correction = true;
      return Axes(tag, t.correction_deg);
    }
    if (tag.name == "Stop") {
      if (stop) return TelegramError::kDuplicate;
      stop = true;
      int value = 0;
      const TelegramError ie = Integer(text, &value);
      if (ie != TelegramError::kNone || (value != 0 && value != 1)) return TelegramError::kBadNumber;
      t.stop = value == 1;
      return TelegramError::kNone;
    }
    return TelegramError::kNone;
  });
  if (e != TelegramError::kNone) return e;
  if (!ipoc) return TelegramError::kMissingIpoc;
  if (!correction) return TelegramError::kMissingAxes;
  *out = t;
  return TelegramError::kNone;
}

size_t FormatRobotTelegram(const RobotTelegram& t, char* out, size_t capacity) {
  char* end = out + capacity;
  char* p = Append(out, end, "<Rob Type=\"KUKA\">");
  p = AppendAxes(p, end, "AIPos", t.actual_deg);
  if (t.has_setpoint) p = AppendAxes(p, end, "ASPos", t.setpoint_deg);
  if (t.late >= 0) {
    p = Append(p, end, "<Delay D=\"");
    p = AppendInteger(p, end, t.late);
    p = Append(p, end, "\" />");
  }
  p = Append(p, end, "<IPOC>");
  p = AppendUnsigned(p, end, t.ipoc);
  p = Append(p, end, "</IPOC></Rob>");
  return p ? static_cast<size_t>(p - out) : 0;
}

size_t FormatSensorTelegram(const SensorTelegram& t, const char* type, char* out, size_t capacity) {
  char* end = out + capacity;
  char* p = Append(out, end, "<Sen Type=\"");
  p = Append(p, end, type);
  p = Append(p, end, "\">");
  p = AppendAxes(p, end, "AK", t.correction_deg);
  p = Append(p, end, t.stop ? "<Stop>1</Stop>" : "<Stop>0</Stop>");
  p = Append(p, end, "<IPOC>");
  p = AppendUnsigned(p, end, t.ipoc);
  p = Append(p, end, "</IPOC></Sen>");
  return p ? static_cast<size_t>(p - out) : 0;
}

double JointConvention::ToUrdf(int axis, double kuka_deg) const {
  return sign[axis] * kuka_deg * (M_PI / 180.0) + offset_rad[axis];
}

double JointConvention::ToKuka(int axis, double urdf_rad) const {
  return sign[axis] * (urdf_rad - offset_rad[axis]) * (180.0 / M_PI);
}

}  // namespace avt::kuka
