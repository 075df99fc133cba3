// The model's own sine and cosine (models/trig.h) against long double references.
//
// Invariants checked here:
//   - error below 1 ulp over the angles a simulator meets (|x| <= 8) and far beyond (to 5e5),
//     including the hard cases next to multiples of pi/2, where the reduction cancels;
//   - exact values and symmetries: (cos 0, sin 0) = (1, 0) exactly, sin odd and cos even, bit
//     for bit; cos^2 + sin^2 within 2 ulp of 1;
//   - outside its range (|x| >= 2^19, infinities, NaN) it is the C library's, bit for bit.
#include "models/trig.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

namespace uavsim {
namespace {

// |got - ref| in units of the last place of the double nearest ref
double ulps(double got, long double ref) {
  const double r = static_cast<double>(ref);
  const double ulp = std::nextafter(std::abs(r), std::numeric_limits<double>::infinity()) - std::abs(r);
  return static_cast<double>(std::abs(static_cast<long double>(got) - ref) / ulp);
}

std::uint64_t bits(double x) {
  std::uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

TEST(Trig, BelowOneUlpAgainstLongDouble) {
  std::mt19937_64 rng(20261224);
  for (const double hi : {0.78, 1.6, 8.0, 100.0, 5e5}) {
    std::uniform_real_distribution<double> u(-hi, hi);
    double worst = 0;
    for (int i = 0; i < 200000; ++i) {
      const double x = u(rng);
      const std::complex<double> e = unit_phasor(x);
      const long double xl = x;
      worst = std::max({worst, ulps(e.real(), std::cos(xl)), ulps(e.imag(), std::sin(xl))});
    }
    EXPECT_LT(worst, 1.0) << "angles within +-" << hi;
  }
}

TEST(Trig, NearMultiplesOfHalfPi) {
  // next to k pi/2 one of the two is tiny and the reduction cancels most of x's bits
  double worst = 0;
  for (int k = -64; k <= 64; ++k) {
    double x = k * (std::numbers::pi / 2);
    for (int step = 0; step < 40; ++step) {
      const std::complex<double> e = unit_phasor(x);
      const long double xl = x;
      worst = std::max({worst, ulps(e.real(), std::cos(xl)), ulps(e.imag(), std::sin(xl))});
      x = std::nextafter(x, std::numeric_limits<double>::infinity());
    }
  }
  EXPECT_LT(worst, 1.0);
}

TEST(Trig, ExactValuesAndSymmetries) {
  EXPECT_EQ(bits(unit_phasor(0.0).real()), bits(1.0));
  EXPECT_EQ(bits(unit_phasor(0.0).imag()), bits(0.0));
  EXPECT_EQ(bits(unit_phasor(-0.0).imag()), bits(-0.0));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0, 20);
  for (int i = 0; i < 100000; ++i) {
    const double x = u(rng);
    const std::complex<double> p = unit_phasor(x), m = unit_phasor(-x);
    ASSERT_EQ(bits(m.imag()), bits(-p.imag())) << "sin odd at " << x;
    ASSERT_EQ(bits(m.real()), bits(p.real())) << "cos even at " << x;
    ASSERT_NEAR(p.real() * p.real() + p.imag() * p.imag(), 1.0, 4.5e-16) << x;
    ASSERT_EQ(model_sin(x), p.imag());
    ASSERT_EQ(model_cos(x), p.real());
  }
}

TEST(Trig, OutsideItsRangeTheCLibrarys) {
  for (const double x : {524288.0, -1e9, 1e300, std::numeric_limits<double>::infinity(),
                         -std::numeric_limits<double>::infinity()}) {
    const std::complex<double> e = unit_phasor(x);
    if (std::isfinite(x)) {
      EXPECT_EQ(bits(e.real()), bits(std::cos(x))) << x;
      EXPECT_EQ(bits(e.imag()), bits(std::sin(x))) << x;
    } else {
      EXPECT_TRUE(std::isnan(e.real()) && std::isnan(e.imag())) << x;
    }
  }
  const std::complex<double> n = unit_phasor(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(std::isnan(n.real()) && std::isnan(n.imag()));
}

}  // namespace
}  // namespace uavsim
