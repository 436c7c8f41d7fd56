// The Kinect v1's raw 11-bit depth (its disparity) and metres, both ways. The sensor reports a
// value that falls with the inverse of the distance; we use the fit widely used with libfreenect
// (Magnenat's tangent fit of the sensor's disparity curve): z = 0.1236 m * tan(raw / 2842.5 + 1.1863),
// valid for raw < 2047 (2047 means "no reading"). One raw step is ~2.9 mm at 1 m and ~12 mm at
// 2 m, the quantisation a Kinect v1 has. Not a per-device calibration: a device's own constants
// (libfreenect's registration tables) would be better where they are known.
#pragma once

#include <cmath>
#include <cstdint>

namespace avt::plugins::kinect {

inline constexpr uint16_t kRawInvalid = 2047;

inline double RawToMetres(uint16_t raw) {
  if (raw >= kRawInvalid) return 0.0;
  return 0.1236 * std::tan(raw / 2842.5 + 1.1863);
}

// The raw value whose depth is nearest to z (m); kRawInvalid for no reading (z <= 0, not finite,
// or beyond what 11 bits reach).
inline uint16_t MetresToRaw(double z) {
  if (!(z > 0.0) || !std::isfinite(z)) return kRawInvalid;
  const double raw = (std::atan(z / 0.1236) - 1.1863) * 2842.5;
  if (raw < 0.0 || raw >= kRawInvalid - 0.5) return kRawInvalid;
  return static_cast<uint16_t>(std::lround(raw));
}

}  // namespace avt::plugins::kinect
