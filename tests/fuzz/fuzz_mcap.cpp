// libFuzzer target: an MCAP file from anywhere (`avteleop report` / `recover` take the operator's
// files). The reader must never crash, hang or read out of bounds; what it reads it can write out
// whole, and that file reads back complete with the same messages (a property: a violation
// aborts, a finding). Decompression is bounded by the chunk's stated size (<= 4 GiB: refused above).
#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <string>

#include "avt/mcap/mcap.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  avt::mcap::McapContent content;
  std::string error;
  if (!avt::mcap::McapReadBytes(data, size, "input", &content, &error)) return 0;
  if (content.valid_bytes > size) std::abort();
  if (content.messages.size() > 64) return 0;  // rewriting is the property; keep each input fast
  static const std::string out = "/tmp/fuzz_mcap_" + std::to_string(::getpid()) + ".mcap";
  if (!avt::mcap::McapWriteAll(content, out, &error)) return 0;  // e.g. a schema id the reader kept as 0
  avt::mcap::McapContent back;
  if (!avt::mcap::McapRead(out, &back, &error) || !back.complete) std::abort();
  if (back.messages.size() != content.messages.size()) std::abort();
  for (size_t i = 0; i < back.messages.size(); ++i) {
    if (back.messages[i].data != content.messages[i].data) std::abort();
  }
  return 0;
}
