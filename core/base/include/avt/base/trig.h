// sin, cos and atan2 for the control loop: inline, no library call, no errno, to within a few
// units in the last place of libm's (tests/base/test_trig.cpp measures it against libm over the
// whole range the loop sees and beyond).
//
// Why: one controller period takes six joint angles' sines and cosines and five atan2 (Eq. (1)'s
// roll, pitch, yaw and Table 1 LC2's reference); through libm's correctly rounded routines they
// were a fifth of the period's instructions (callgrind, 2026-12-21). Arguments the fast paths do
// not cover (|x| >= 1e5, NaN, Inf; atan2 of zeros, infinities or NaN) go to libm, so every result
// is still defined as std's is.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace avt {

namespace trig_detail {
// pi/2 in three parts: the first two with 33 significant bits, so that k * part is exact for the
// |k| < 2^20 the reduction below allows (Cody and Waite's reduction)
inline constexpr double kHalfPi1 = 1.5707963267341256;
inline constexpr double kHalfPi2 = 6.077100506303966e-11;
inline constexpr double kHalfPi3 = 2.0222662487959506e-21;
inline constexpr double kTwoOverPi = 0.6366197723675814;
inline constexpr double kHalfPi = 1.5707963267948966;
inline constexpr double kPi = 3.141592653589793;

// Taylor series on |r| <= pi/4 (+ the reduction's rounding): the first omitted terms, r^17/17!
// and r^18/18!, are below 5e-17 there
template <typename T>
inline T SinPoly(T r) {
  const T r2 = r * r;
  T p = r2 * 0.0 - 1.0 / 1307674368000.0;   // -1/15!
  p = p * r2 + 1.0 / 6227020800.0;          // 1/13!
  p = p * r2 - 1.0 / 39916800.0;            // -1/11!
  p = p * r2 + 1.0 / 362880.0;              // 1/9!
  p = p * r2 - 1.0 / 5040.0;                // -1/7!
  p = p * r2 + 1.0 / 120.0;                 // 1/5!
  p = p * r2 - 1.0 / 6.0;                   // -1/3!
  return r + r * r2 * p;
}
template <typename T>
inline T CosPoly(T r) {
  const T r2 = r * r;
  T p = r2 * 0.0 + 1.0 / 20922789888000.0;  // 1/16!
  p = p * r2 - 1.0 / 87178291200.0;         // -1/14!
  p = p * r2 + 1.0 / 479001600.0;           // 1/12!
  p = p * r2 - 1.0 / 3628800.0;             // -1/10!
  p = p * r2 + 1.0 / 40320.0;               // 1/8!
  p = p * r2 - 1.0 / 720.0;                 // -1/6!
  p = p * r2 + 1.0 / 24.0;                  // 1/4!
  return 1.0 - r2 * 0.5 + r2 * r2 * p;
}

// atan(u) for |u| <= tan(pi/24) = 0.1317: the Taylor series to u^17; the first omitted term,
// u^19/19, is below 1e-17 |u|
// The polynomial in u^2 by Estrin's scheme (pairs, then pairs of pairs): a dependency chain of
// three multiply-adds where Horner's rule has seven (Atan2 sits on the controller's critical path)
inline double AtanPoly(double u) {
  const double u2 = u * u, u4 = u2 * u2, u8 = u4 * u4;
  const double q0 = -1.0 / 3.0 + u2 * (1.0 / 5.0), q1 = -1.0 / 7.0 + u2 * (1.0 / 9.0);
  const double q2 = -1.0 / 11.0 + u2 * (1.0 / 13.0), q3 = -1.0 / 15.0 + u2 * (1.0 / 17.0);
  const double p = (q0 + u4 * q1) + u8 * (q2 + u4 * q3);
  return u + u * u2 * p;
}
}  // namespace trig_detail

// *s = sin(x), *c = cos(x).
inline void SinCos(double x, double* s, double* c) {
  using namespace trig_detail;
  if (!(std::abs(x) < 1e5)) {  // NaN, Inf and arguments past the three-part reduction
    *s = std::sin(x);
    *c = std::cos(x);
    return;
  }
  const double kd = static_cast<double>(static_cast<int64_t>(x * kTwoOverPi + (x >= 0.0 ? 0.5 : -0.5)));
  const double r = ((x - kd * kHalfPi1) - kd * kHalfPi2) - kd * kHalfPi3;
  const double sr = SinPoly(r), cr = CosPoly(r);
  switch (static_cast<int64_t>(kd) & 3) {
    case 0: *s = sr; *c = cr; break;
    case 1: *s = cr; *c = -sr; break;
    case 2: *s = -sr; *c = -cr; break;
    default: *s = -cr; *c = sr; break;
  }
}

// SinCos of n angles at once, for a chain's joints: two angles per SSE2 instruction (GCC's vector
// arithmetic on __m128d, the same polynomials); the quadrant's swap and signs by masks instead of
// a branch. An angle outside the fast path's range (or NaN) sends the whole call to SinCos.
inline void SinCosMany(const double* x, int n, double* s, double* c) {
  using namespace trig_detail;
  bool all_in_range = true;
  for (int i = 0; i < n; ++i) all_in_range &= std::abs(x[i]) < 1e5;
  int i = 0;
#if defined(__SSE2__)
  if (all_in_range) {
    const __m128i one = _mm_set1_epi32(1), two = _mm_set1_epi32(2);
    const __m128d sign = _mm_set1_pd(-0.0);
    for (; i + 2 <= n; i += 2) {
      const __m128d xv = _mm_loadu_pd(x + i);
      const __m128i k32 = _mm_cvtpd_epi32(_mm_mul_pd(xv, _mm_set1_pd(kTwoOverPi)));  // nearest
      const __m128d kd = _mm_cvtepi32_pd(k32);
      const __m128d r = ((xv - kd * kHalfPi1) - kd * kHalfPi2) - kd * kHalfPi3;
      const __m128d sr = SinPoly(r), cr = CosPoly(r);
      // each lane's quadrant bits as a 64-bit mask: the two int32 spread to both halves of a lane
      const __m128i k64 = _mm_shuffle_epi32(k32, _MM_SHUFFLE(1, 1, 0, 0));
      const __m128d swap = _mm_castsi128_pd(_mm_cmpeq_epi32(_mm_and_si128(k64, one), one));
      const __m128d neg_s = _mm_castsi128_pd(_mm_cmpeq_epi32(_mm_and_si128(k64, two), two));
      const __m128d neg_c = _mm_castsi128_pd(
          _mm_cmpeq_epi32(_mm_and_si128(_mm_add_epi32(k64, one), two), two));
      const __m128d sv = _mm_or_pd(_mm_and_pd(swap, cr), _mm_andnot_pd(swap, sr));
      const __m128d cv = _mm_or_pd(_mm_and_pd(swap, sr), _mm_andnot_pd(swap, cr));
      _mm_storeu_pd(s + i, _mm_xor_pd(sv, _mm_and_pd(neg_s, sign)));
      _mm_storeu_pd(c + i, _mm_xor_pd(cv, _mm_and_pd(neg_c, sign)));
    }
  }
#endif
  for (; i < n; ++i) SinCos(x[i], &s[i], &c[i]);
}

// atan2(y, x), the angle of (x, y) in [-pi, pi].
inline double Atan2(double y, double x) {
  using namespace trig_detail;
  const double ax = std::abs(x), ay = std::abs(y);
  // zeros (signed results), infinities and NaN: as libm defines them
  if (!(ax <= std::numeric_limits<double>::max() && ay <= std::numeric_limits<double>::max()) || (ax == 0.0 && ay == 0.0)) return std::atan2(y, x);
  const bool swap = ay > ax;
  const double t = swap ? ax / ay : ay / ax;  // in [0, 1]
  // atan(t) = atan(c) + atan((t - c) / (1 + t c)), c = tan(k pi / 12) nearest t: |u| <= tan(pi/24)
  double a;
  if (t <= 0.13165249758739585) {  // tan(pi/24)
    a = AtanPoly(t);
  } else if (t <= 0.41421356237309503) {  // tan(3 pi/24)
    constexpr double c = 0.2679491924311227;  // tan(pi/12)
    a = 0.26179938779914946 + AtanPoly((t - c) / (1.0 + t * c));
  } else if (t <= 0.7673269879789604) {  // tan(5 pi/24)
    constexpr double c = 0.5773502691896257;  // tan(pi/6)
    a = 0.5235987755982989 + AtanPoly((t - c) / (1.0 + t * c));
  } else {
    a = 0.7853981633974483 + AtanPoly((t - 1.0) / (1.0 + t));
  }
  if (swap) a = kHalfPi - a;
  if (x < 0.0) a = kPi - a;
  return std::signbit(y) ? -a : a;
}

}  // namespace avt
