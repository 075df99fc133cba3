#pragma once
// The model's sine and cosine, the project's own: the same bits on every machine and C library
// (a libm's sin and cos may differ by an ulp between versions and vendors, and with them every
// trajectory hash), and without the C library's rounding-mode save and restore around each
// call (glibc's sincos spends half its time there; docs/performance.md).
//
// The method is the classic one of fdlibm (Sun's freely distributable libm, kept in FreeBSD's
// msun): the argument reduced by multiples of pi/2 in three parts (Cody and Waite), exact for
// |x| < 2^20 pi/2, then minimax polynomials on [-pi/4, pi/4] with the reduction's tail carried
// in. Error below 1 ulp (tests/models/trig_test.cpp measures it against long double). Arguments
// beyond 2^19 (no angle of this simulator comes near) and non-finite ones go to the C library.

#include <cmath>
#include <complex>
#include <bit>
#include <cstdint>

namespace uavsim {

namespace trig_detail {

inline double kernel_sin(double x, double y) {  // sin(x + y), |x| <= pi/4, |y| << ulp(x)
  constexpr double S1 = -1.66666666666666324348e-01, S2 = 8.33333333332248946124e-03,
                   S3 = -1.98412698298579493134e-04, S4 = 2.75573137070700676789e-06,
                   S5 = -2.50507602534068634195e-08, S6 = 1.58969099521155010221e-10;
  const double z = x * x, w = z * z, v = z * x;
  const double r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
  return x - ((z * (0.5 * y - v * r) - y) - v * S1);
}

inline double kernel_cos(double x, double y) {  // cos(x + y), |x| <= pi/4, |y| << ulp(x)
  constexpr double C1 = 4.16666666666666019037e-02, C2 = -1.38888888888741095749e-03,
                   C3 = 2.48015872894767294178e-05, C4 = -2.75573143513906633035e-07,
                   C5 = 2.08757232129817482790e-09, C6 = -1.13596475577881948265e-11;
  const double z = x * x, w = z * z;
  const double r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
  const double hz = 0.5 * z, one_hz = 1.0 - hz;
  return one_hz + (((1.0 - one_hz) - hz) + (z * r - x * y));
}

inline int exponent_of(double x) {
  return static_cast<int>((std::bit_cast<std::uint64_t>(x) >> 52) & 0x7ff);
}

}  // namespace trig_detail

// (cos x, sin x)
inline std::complex<double> unit_phasor(double x) {
  using namespace trig_detail;
  const double ax = std::abs(x);
  if (ax <= 0.78539816339744827900) return {kernel_cos(x, 0.0), kernel_sin(x, 0.0)};
  if (!(ax < 524288.0)) return {std::cos(x), std::sin(x)};  // also NaN and infinities
  // x = n pi/2 + (y0 + y1)
  constexpr double kInvPio2 = 6.36619772367581382433e-01;
  constexpr double kPio2_1 = 1.57079632673412561417e+00, kPio2_1t = 6.07710050650619224932e-11;
  constexpr double kPio2_2 = 6.07710050630396597660e-11, kPio2_2t = 2.02226624879595063154e-21;
  constexpr double kPio2_3 = 2.02226624871116645580e-21, kPio2_3t = 8.47842766036889956997e-32;
  const double fn = std::nearbyint(x * kInvPio2);
  const int n = static_cast<int>(fn);
  double r = x - fn * kPio2_1, w = fn * kPio2_1t;
  double y0 = r - w;
  const int j = exponent_of(x);
  if (j - exponent_of(y0) > 16) {  // cancellation: the second part of pi/2
    const double t = r;
    w = fn * kPio2_2;
    r = t - w;
    w = fn * kPio2_2t - ((t - r) - w);
    y0 = r - w;
    if (j - exponent_of(y0) > 49) {  // and the third
      const double t2 = r;
      w = fn * kPio2_3;
      r = t2 - w;
      w = fn * kPio2_3t - ((t2 - r) - w);
      y0 = r - w;
    }
  }
  const double y1 = (r - y0) - w;
  const double s = kernel_sin(y0, y1), c = kernel_cos(y0, y1);
  switch (n & 3) {
    case 0: return {c, s};
    case 1: return {-s, c};
    case 2: return {-c, -s};
    default: return {s, -c};
  }
}

inline double model_sin(double x) { return unit_phasor(x).imag(); }
inline double model_cos(double x) { return unit_phasor(x).real(); }

}  // namespace uavsim
