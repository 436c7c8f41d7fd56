#include "avt/ati/rdt.h"

namespace avt::ati {

namespace {

void Put16(uint8_t* p, uint16_t v) {
  p[0] = static_cast<uint8_t>(v >> 8);
  p[1] = static_cast<uint8_t>(v);
}
void Put32(uint8_t* p, uint32_t v) {
  p[0] = static_cast<uint8_t>(v >> 24);
  p[1] = static_cast<uint8_t>(v >> 16);
  p[2] = static_cast<uint8_t>(v >> 8);
  p[3] = static_cast<uint8_t>(v);
}
uint16_t Get16(const uint8_t* p) { return static_cast<uint16_t>((p[0] << 8) | p[1]); }
uint32_t Get32(const uint8_t* p) {
  return (static_cast<uint32_t>(p[0]) << 24) | (static_cast<uint32_t>(p[1]) << 16) | (static_cast<uint32_t>(p[2]) << 8) |
         static_cast<uint32_t>(p[3]);
}

}  // namespace

void EncodeRequest(const RdtRequest& request, uint8_t out[kRdtRequestBytes]) {
  Put16(out, kRdtHeader);
  Put16(out + 2, request.command);
  Put32(out + 4, request.count);
}

bool DecodeRequest(const uint8_t* data, size_t size, RdtRequest* out) {
  if (size != kRdtRequestBytes || Get16(data) != kRdtHeader) return false;
  out->command = Get16(data + 2);
  out->count = Get32(data + 4);
  return true;
}

void EncodeRecord(const RdtRecord& record, uint8_t out[kRdtRecordBytes]) {
  Put32(out, record.rdt_sequence);
  Put32(out + 4, record.ft_sequence);
  Put32(out + 8, record.status);
  for (int i = 0; i < 6; ++i) Put32(out + 12 + 4 * i, static_cast<uint32_t>(record.counts[i]));
}

bool DecodeRecord(const uint8_t* data, size_t size, RdtRecord* out) {
  if (size != kRdtRecordBytes) return false;
  out->rdt_sequence = Get32(data);
  out->ft_sequence = Get32(data + 4);
  out->status = Get32(data + 8);
  for (int i = 0; i < 6; ++i) out->counts[i] = static_cast<int32_t>(Get32(data + 12 + 4 * i));
  return true;
}

}  // namespace avt::ati
