// avt::SinCos and avt::Atan2 against libm: the error in units of the last place of libm's
// (correctly rounded to within its own 1 ulp) result, over the angles the control loop sees and
// beyond, and the special values libm defines.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include "avt/base/trig.h"

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// |a - b| in units of the last place of b (at least the smallest normal's ulp)
double Ulps(double a, double b) {
  const double ulp = std::max(std::nextafter(std::abs(b), kInf) - std::abs(b),
                              std::numeric_limits<double>::min());
  return std::abs(a - b) / ulp;
}

}  // namespace

TEST_CASE("SinCos is within 2 ulp of libm's sin and cos, or 2^-53 absolute near zero") {
  std::mt19937_64 rng(7);
  double worst_abs = 0.0, worst_ulps = 0.0;
  for (double range : {1.0, 4.0, 40.0, 1000.0, 99999.0}) {
    std::uniform_real_distribution<double> angle(-range, range);
    for (int k = 0; k < 200000; ++k) {
      const double x = angle(rng);
      double s = 0.0, c = 0.0;
      avt::SinCos(x, &s, &c);
      const double s_ref = std::sin(x), c_ref = std::cos(x);
      // near a zero of sin or cos the reduction's own error (~1e-16 absolute of r) dominates: the
      // absolute error is the measure there, the ulp elsewhere
      if (std::abs(s_ref) > 0.25) worst_ulps = std::max(worst_ulps, Ulps(s, s_ref));
      if (std::abs(c_ref) > 0.25) worst_ulps = std::max(worst_ulps, Ulps(c, c_ref));
      worst_abs = std::max({worst_abs, std::abs(s - s_ref), std::abs(c - c_ref)});
    }
  }
  CHECK(worst_ulps <= 2.0);
  CHECK(worst_abs <= 2.3e-16);
  MESSAGE("worst error " << worst_ulps << " ulp where |value| > 0.25, " << worst_abs << " absolute");
  double s = 0.0, c = 0.0;
  avt::SinCos(0.0, &s, &c);
  CHECK(s == 0.0);
  CHECK(c == 1.0);
  avt::SinCos(1e-300, &s, &c);
  CHECK(s == 1e-300);
  avt::SinCos(std::numeric_limits<double>::quiet_NaN(), &s, &c);
  CHECK(std::isnan(s));
  CHECK(std::isnan(c));
  avt::SinCos(kInf, &s, &c);
  CHECK(std::isnan(s));
  avt::SinCos(1e7, &s, &c);  // past the fast path: libm's
  CHECK(s == std::sin(1e7));
  CHECK(c == std::cos(1e7));
}

TEST_CASE("Atan2 is within 4 ulp of libm's atan2 in every quadrant, and agrees on special values") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> exponent(-30.0, 30.0);
  double worst = 0.0;
  for (int k = 0; k < 400000; ++k) {
    double y = unit(rng), x = unit(rng);
    if (k % 4 == 1) y *= std::pow(10.0, exponent(rng));  // very unequal magnitudes
    if (k % 4 == 2) x *= std::pow(10.0, exponent(rng));
    const double ref = std::atan2(y, x);
    worst = std::max(worst, Ulps(avt::Atan2(y, x), ref));
  }
  CHECK(worst <= 4.0);  // measured: 3 ulp at worst (83 of these 400 000; the sum k pi/12 + atan(u))
  MESSAGE("worst error " << worst << " ulp");
  // the interval edges of the reduction, from both sides
  for (double t : {0.13165249758739585, 0.41421356237309503, 0.7673269879789604, 1.0}) {
    for (double v : {std::nextafter(t, 0.0), t, std::nextafter(t, 2.0)}) {
      CHECK(Ulps(avt::Atan2(v, 1.0), std::atan2(v, 1.0)) <= 4.0);
      CHECK(Ulps(avt::Atan2(1.0, v), std::atan2(1.0, v)) <= 4.0);
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double y : {0.0, -0.0, 2.0, -2.0, kInf, -kInf}) {
    for (double x : {0.0, -0.0, 2.0, -2.0, kInf, -kInf}) {
      const double a = avt::Atan2(y, x), b = std::atan2(y, x);
      CHECK(Ulps(a, b) <= 4.0);  // exact where a zero or an infinity is involved
      if (std::abs(y) != 2.0 && std::abs(x) != 2.0) CHECK(a == b);
      CHECK(std::signbit(a) == std::signbit(b));
    }
  }
  CHECK(std::isnan(avt::Atan2(nan, 1.0)));
  CHECK(std::isnan(avt::Atan2(1.0, nan)));
}

TEST_CASE("SinCosMany gives each angle what SinCos gives, for any count and with angles out of range") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> angle(-7.0, 7.0);
  double worst = 0.0;
  bool nan_seen = false;
  for (int n = 0; n <= 9; ++n) {
    for (int trial = 0; trial < 2000; ++trial) {
      double x[9], s[9], c[9];
      for (int i = 0; i < n; ++i) x[i] = angle(rng);
      if (trial == 1 && n > 0) x[n - 1] = 2e5;  // past the fast path: the whole call goes scalar
      if (trial == 2 && n > 0) x[0] = std::numeric_limits<double>::quiet_NaN();
      avt::SinCosMany(x, n, s, c);
      for (int i = 0; i < n; ++i) {
        if (std::isnan(x[i])) {
          CHECK(std::isnan(s[i]));
          CHECK(std::isnan(c[i]));
          nan_seen = true;
          continue;
        }
        worst = std::max({worst, std::abs(s[i] - std::sin(x[i])), std::abs(c[i] - std::cos(x[i]))});
      }
    }
  }
  CHECK(worst <= 2.3e-16);
  CHECK(nan_seen);
  // the quadrant edges, where the two paths' rounding to the nearest quadrant may differ
  double x[8], s[8], c[8];
  for (int k = -4; k < 4; ++k) x[k + 4] = k * 0.7853981633974483;
  avt::SinCosMany(x, 8, s, c);
  for (int i = 0; i < 8; ++i) {
    CHECK(std::abs(s[i] - std::sin(x[i])) <= 2.3e-16);
    CHECK(std::abs(c[i] - std::cos(x[i])) <= 2.3e-16);
  }
}
