// libFuzzer target: ATI RDT records and requests off the network. A decoded one encodes back to
// the same bytes (a property: a violation aborts, a finding).
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "avt/ati/rdt.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  avt::ati::RdtRecord record;
  if (avt::ati::DecodeRecord(data, size, &record)) {
    uint8_t back[avt::ati::kRdtRecordBytes];
    avt::ati::EncodeRecord(record, back);
    if (std::memcmp(back, data, sizeof back) != 0) std::abort();
  }
  avt::ati::RdtRequest request;
  if (avt::ati::DecodeRequest(data, size, &request)) {
    uint8_t back[avt::ati::kRdtRequestBytes];
    avt::ati::EncodeRequest(request, back);
    if (std::memcmp(back, data, sizeof back) != 0) std::abort();
  }
  return 0;
}
