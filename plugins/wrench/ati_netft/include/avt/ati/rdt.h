// ATI Net F/T's Raw Data Transfer (RDT) protocol over UDP (port 49152 on the sensor): 8-byte
// requests to the sensor, 36-byte records back, every field big-endian.
//   request: uint16 header 0x1234, uint16 command, uint32 sample count (0: stream until stopped)
//   record:  uint32 rdt_sequence, uint32 ft_sequence, uint32 status, int32 Fx Fy Fz Tx Ty Tz
// Forces and torques are in counts: divide by the calibration's counts per force and per torque
// unit (the sensor's web page or its calibration file gives them; the plugin takes them as
// parameters).
#pragma once

#include <cstddef>
#include <cstdint>

namespace avt::ati {

constexpr uint16_t kRdtHeader = 0x1234;
constexpr size_t kRdtRequestBytes = 8;
constexpr size_t kRdtRecordBytes = 36;

enum class RdtCommand : uint16_t {
  kStop = 0x0000,             // stop streaming
  kStartRealTime = 0x0002,    // real-time streaming: one record per sample
  kStartBuffered = 0x0003,    // buffered streaming (not used here)
  kStartMultiUnit = 0x0004,   // multi-unit streaming (not used here)
  kResetThreshold = 0x0041,   // reset the threshold latch
  kSetSoftwareBias = 0x0042,  // bias: the current reading becomes zero
};

struct RdtRequest {
  uint16_t command = 0;
  uint32_t count = 0;
};

struct RdtRecord {
  uint32_t rdt_sequence = 0;  // the record's number since streaming started
  uint32_t ft_sequence = 0;   // the sensor's internal sample number
  uint32_t status = 0;        // 0: healthy; any other bit is a condition (saturation, a fault)
  int32_t counts[6] = {};     // Fx Fy Fz Tx Ty Tz
};

void EncodeRequest(const RdtRequest& request, uint8_t out[kRdtRequestBytes]);
// false unless exactly 8 bytes with the header
bool DecodeRequest(const uint8_t* data, size_t size, RdtRequest* out);
void EncodeRecord(const RdtRecord& record, uint8_t out[kRdtRecordBytes]);
// false unless exactly 36 bytes
bool DecodeRecord(const uint8_t* data, size_t size, RdtRecord* out);

}  // namespace avt::ati
