// Oracles for the paper's model, eq. (4)-(6).
//
// Invariants checked here:
//   - constant yaw rate at constant speed traces a circle of radius v / omega (analytic helix
//     with a constant pitch), to within 1 mm per tick and over many ticks;
//   - a speed ramp that meets its limit mid-tick matches an independent fine quadrature;
//   - eq. (4): speed changes by f_l a_l dt (10 up, 40 down) and is clamped; rates are f * a;
//   - pitch stops at its limit within a tick; yaw stays in (-pi, pi];
//   - randomized: every step keeps the state within the airframe's limits (failing seed printed).
#include "models/kinematics.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstring>
#include <numbers>
#include <random>

namespace uavsim {
namespace {

constexpr double kPi = std::numbers::pi;

// independent oracle: composite midpoint rule with a very fine grid over the analytic state
Eigen::Vector3d fine_displacement(double v0, double acc, double vmin, double vmax, double th0,
                                  double wt, double lim, double psi0, double wp, double T) {
  const int n = 200000;
  const double h = T / n;
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) * h;
    const double v = std::clamp(v0 + acc * t, vmin, vmax);
    const double th = std::clamp(th0 + wt * t, -lim, lim);
    d += h * v * heading_vector(th, psi0 + wp * t);
  }
  return d;
}

TEST(Kinematics, ConstantYawRateTracesCircleOfRadiusVOverOmega) {
  const Airframe a;
  KinState s;
  s.speed_mps = 150.0;
  s.yaw_rad = 0.3;
  const Trend f{0, 0, 1};
  const double w = a.yaw_rate_max_rps, R = s.speed_mps / w;
  // centre of the turn: to the left of the heading (counter-clockwise)
  const Eigen::Vector2d c(s.pos_m.x() - R * std::sin(s.yaw_rad),
                          s.pos_m.y() + R * std::cos(s.yaw_rad));
  const double dt = 0.1;
  for (int k = 1; k <= 500; ++k) {
    s = step(a, s, f, dt);
    const double psi = 0.3 + w * dt * k;
    const Eigen::Vector2d expect(c.x() + R * std::sin(psi), c.y() - R * std::cos(psi));
    ASSERT_NEAR(s.pos_m.x(), expect.x(), 1e-6 * k) << "tick " << k;
    ASSERT_NEAR(s.pos_m.y(), expect.y(), 1e-6 * k) << "tick " << k;
    ASSERT_NEAR(s.pos_m.z(), 0.0, 1e-9);
    ASSERT_NEAR(std::hypot(s.pos_m.x() - c.x(), s.pos_m.y() - c.y()), R, 1e-6 * k);
  }
}

TEST(Kinematics, ConstantPitchAndYawRateGivesHelixWithinOneMillimetrePerTick) {
  Airframe a;
  a.pitch_limit_rad = 1.2;
  KinState s;
  s.speed_mps = 200.0;
  s.pitch_rad = 0.4;  // held: no pitch rate
  const Trend f{0, 0, -1};
  const double w = -a.yaw_rate_max_rps;
  const double vh = s.speed_mps * std::cos(s.pitch_rad), vz = s.speed_mps * std::sin(s.pitch_rad);
  const double R = vh / std::abs(w);
  const double dt = 0.5;  // a long tick: exactness, not small steps
  for (int k = 1; k <= 40; ++k) {
    s = step(a, s, f, dt);
    const double t = k * dt, psi = w * t;
    // clockwise circle from the origin heading +x: centre at (0, -R)
    ASSERT_NEAR(s.pos_m.x(), R * std::sin(-psi), 1e-3 * k);
    ASSERT_NEAR(s.pos_m.y(), -R + R * std::cos(psi), 1e-3 * k);
    ASSERT_NEAR(s.pos_m.z(), vz * t, 1e-9 * k);
  }
}

TEST(Kinematics, SpeedRampMeetingItsLimitMidTickMatchesFineQuadrature) {
  const Airframe a;  // a_l = 10 up, v_max = 300
  KinState s;
  s.speed_mps = 299.5;  // reaches 300 after 0.05 s of a 0.4 s tick
  s.pitch_rad = 0.1;
  s.yaw_rad = -2.0;
  const Trend f{1, 1, 1};
  const double dt = 0.4;
  const KinState n = step(a, s, f, dt);
  const Eigen::Vector3d d = fine_displacement(299.5, 10, 100, 300, 0.1, a.pitch_rate_max_rps,
                                              a.pitch_limit_rad, -2.0, a.yaw_rate_max_rps, dt);
  EXPECT_LT((n.pos_m - s.pos_m - d).norm(), 1e-3);
  EXPECT_DOUBLE_EQ(n.speed_mps, 300.0);
}

TEST(Kinematics, PitchLimitReachedMidTickMatchesFineQuadrature) {
  const Airframe a;
  KinState s;
  s.speed_mps = 250;
  s.pitch_rad = a.pitch_limit_rad - 0.02;  // limit after ~0.04 s
  const Trend f{-1, 1, 0};
  const double dt = 0.3;
  const KinState n = step(a, s, f, dt);
  const Eigen::Vector3d d = fine_displacement(250, -40, 100, 300, s.pitch_rad, a.pitch_rate_max_rps,
                                              a.pitch_limit_rad, 0, 0, dt);
  EXPECT_LT((n.pos_m - s.pos_m - d).norm(), 1e-3);
  EXPECT_DOUBLE_EQ(n.pitch_rad, a.pitch_limit_rad);
  EXPECT_DOUBLE_EQ(n.speed_mps, 250 - 40 * dt);
}

// The closed form switches from a power series to the exact expression at |w T| = 2: both sides,
// and rates that cancel (w_theta = w_psi) or double, against the independent fine quadrature.
TEST(Kinematics, ClosedFormMatchesFineQuadratureOnBothBranches) {
  Airframe a;
  a.yaw_rate_max_rps = 1.7;
  a.pitch_rate_max_rps = 0.9;
  a.pitch_limit_rad = 1.4;
  for (double dt : {0.05, 0.7, 1.9}) {
    for (const Trend f : {Trend{1, 1, 1}, Trend{-1, -1, 1}, Trend{0, 1, -1}, Trend{1, 0, 1}}) {
      KinState s;
      s.speed_mps = 180;
      s.pitch_rad = -0.2;
      s.yaw_rad = 2.5;
      const KinState n = step(a, s, f, dt);
      const double acc = f.f_l > 0 ? a.accel_up_mps2 : (f.f_l < 0 ? -a.accel_down_mps2 : 0.0);
      const Eigen::Vector3d d = fine_displacement(
          180, acc, a.speed_min_mps, a.speed_max_mps, -0.2, f.f_pitch * a.pitch_rate_max_rps,
          a.pitch_limit_rad, 2.5, f.f_yaw * a.yaw_rate_max_rps, dt);
      EXPECT_LT((n.pos_m - s.pos_m - d).norm(), 1e-4 * dt) << "dt " << dt;
    }
  }
}

// F(w) by its power series summed in long double to convergence: the oracle for speed_weight's
// twelve-term polynomials in double
std::complex<long double> speed_weight_oracle(double v0, double acc, double w, double T) {
  const long double x = static_cast<long double>(w) * T;
  std::complex<long double> c = 1, s0 = 0, s1 = 0;  // c = (ix)^n / n!
  for (int n = 0; n < 80; ++n) {
    s0 += c / static_cast<long double>(n + 1);
    s1 += c / static_cast<long double>(n + 2);
    c *= std::complex<long double>(0, x) / static_cast<long double>(n + 1);
  }
  return static_cast<long double>(v0) * T * s0 + static_cast<long double>(acc) * T * T * s1;
}

bool same_bits(std::complex<double> a, std::complex<double> b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(Kinematics, SpeedWeightSeriesIsAccurateAndExactlyConjugateInW) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wd(-4.0, 4.0), td(1e-4, 1.0), vd(0.0, 400.0),
      ad(-50.0, 50.0);
  int series = 0;
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double w = i % 97 == 0 ? 0.0 : wd(rng), T = td(rng), v0 = vd(rng), acc = ad(rng);
    if (!(std::abs(w * T) <= kSeriesMaxWT)) continue;
    ++series;
    const std::complex<double> f = speed_weight(v0, acc, w, T);
    // within a few rounding errors of the size of its two terms (measured: 4.2e-16)
    const std::complex<long double> r = speed_weight_oracle(v0, acc, w, T);
    const double scale = std::abs(v0 * T) + std::abs(acc * T * T);
    if (scale > 0) {
      const double e = static_cast<double>(
          std::abs(std::complex<long double>(f.real(), f.imag()) - r) / scale);
      worst = std::max(worst, e);
      ASSERT_LT(e, 1e-15) << "w " << w << " T " << T << " v0 " << v0 << " acc " << acc;
    }
    // integrate_piece takes F(-w) as F(w)'s conjugate when level and turning (w != 0; at w = 0
    // the two differ in the sign of a zero): exact in the series
    if (w != 0) {
      ASSERT_TRUE(same_bits(speed_weight(v0, acc, -w, T), std::conj(f))) << "w " << w << " T " << T;
    }
  }
  EXPECT_GT(series, 100000);
  EXPECT_GT(worst, 0.0);  // the oracle and the series are not the same computation
  // at the series' bound, on both sides of it (the closed form beyond), and at zero: exact there
  for (double x : {kSeriesMaxWT, -kSeriesMaxWT, std::nextafter(kSeriesMaxWT, 3.0)}) {
    const std::complex<long double> r = speed_weight_oracle(150, -40, x, 1.0);
    const std::complex<double> f = speed_weight(150, -40, x, 1.0);
    EXPECT_LT(static_cast<double>(std::abs(std::complex<long double>(f.real(), f.imag()) - r)), 190 * 1e-15) << x;
  }
  EXPECT_TRUE(same_bits(speed_weight(150, -40, 0.0, 1.0), {150.0 - 20.0, 0.0}));
}

TEST(Kinematics, Eq4SpeedChangesByTrendTimesAccelerationAndIsClamped) {
  const Airframe a;
  KinState s;
  s.speed_mps = 150;
  EXPECT_DOUBLE_EQ(step(a, s, {1, 0, 0}, 0.1).speed_mps, 151.0);   // +10 m/s^2
  EXPECT_DOUBLE_EQ(step(a, s, {-1, 0, 0}, 0.1).speed_mps, 146.0);  // -40 m/s^2
  EXPECT_DOUBLE_EQ(step(a, s, {0, 0, 0}, 0.1).speed_mps, 150.0);
  s.speed_mps = 101;
  EXPECT_DOUBLE_EQ(step(a, s, {-1, 0, 0}, 0.1).speed_mps, 100.0);  // v_min
  s.speed_mps = 299.9;
  EXPECT_DOUBLE_EQ(step(a, s, {1, 0, 0}, 0.1).speed_mps, 300.0);  // v_max
}

TEST(Kinematics, RatesAreTrendTimesTableOneRates) {
  const Airframe a;
  KinState s;
  s.speed_mps = 100;
  const KinState n = step(a, s, {0, -1, 1}, 0.1);
  EXPECT_DOUBLE_EQ(n.pitch_rate_rps, -kPi / 6);
  EXPECT_DOUBLE_EQ(n.yaw_rate_rps, kPi / 6);
  EXPECT_NEAR(n.pitch_rad, -kPi / 60, 1e-15);
  EXPECT_NEAR(n.yaw_rad, kPi / 60, 1e-15);
}

TEST(Kinematics, StraightLevelFlightIsExact) {
  const Airframe a;
  KinState s;
  s.speed_mps = 123;
  s.yaw_rad = kPi / 2;  // north
  const KinState n = step(a, s, {}, 1.0);
  EXPECT_NEAR(n.pos_m.x(), 0.0, 1e-12);
  EXPECT_NEAR(n.pos_m.y(), 123.0, 1e-12);
}

TEST(Kinematics, YawWrapsIntoHalfOpenInterval) {
  EXPECT_DOUBLE_EQ(wrap_angle(kPi), kPi);
  EXPECT_DOUBLE_EQ(wrap_angle(-kPi), kPi);
  EXPECT_NEAR(wrap_angle(3 * kPi / 2), -kPi / 2, 1e-15);
  EXPECT_NEAR(wrap_angle(-7.0), -7.0 + 2 * kPi, 1e-15);
  const Airframe a;
  KinState s;
  s.speed_mps = 100;
  s.yaw_rad = kPi - 0.01;
  const KinState n = step(a, s, {0, 0, 1}, 0.1);
  EXPECT_GT(n.yaw_rad, -kPi);
  EXPECT_LT(n.yaw_rad, 0.0);  // wrapped past +pi
}

TEST(Kinematics, TwentySevenDistinctTrendsWithZeroFirst) {
  const auto& t = all_trends();
  EXPECT_EQ(t[0], (Trend{0, 0, 0}));
  for (std::size_t i = 0; i < t.size(); ++i)
    for (std::size_t j = i + 1; j < t.size(); ++j) EXPECT_FALSE(t[i] == t[j]);
}

TEST(Kinematics, RedundantTrendsAtLimits) {
  const Airframe a;
  KinState s;
  s.speed_mps = a.speed_max_mps;
  EXPECT_TRUE(trend_is_redundant(a, s, {1, 0, 0}));
  EXPECT_FALSE(trend_is_redundant(a, s, {-1, 0, 0}));
  s.speed_mps = a.speed_min_mps;
  EXPECT_TRUE(trend_is_redundant(a, s, {-1, 0, 0}));
  s.pitch_rad = -a.pitch_limit_rad;
  EXPECT_TRUE(trend_is_redundant(a, s, {0, -1, 0}));
  EXPECT_FALSE(trend_is_redundant(a, s, {0, 1, 0}));
}

// Randomized invariant: from any valid state, any trend keeps speed, pitch and yaw in range,
// and the displacement never exceeds v_max * dt.
TEST(Kinematics, RandomStepsStayWithinLimits) {
  const unsigned seed = 20261213;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const Airframe a;
  for (int trial = 0; trial < 20000; ++trial) {
    KinState s;
    s.speed_mps = a.speed_min_mps + u(rng) * (a.speed_max_mps - a.speed_min_mps);
    s.pitch_rad = (2 * u(rng) - 1) * a.pitch_limit_rad;
    s.yaw_rad = (2 * u(rng) - 1) * kPi;
    const Trend f = all_trends()[trial % 27];
    const double dt = 0.01 + u(rng);
    const KinState n = step(a, s, f, dt);
    ASSERT_GE(n.speed_mps, a.speed_min_mps) << "seed " << seed << " trial " << trial;
    ASSERT_LE(n.speed_mps, a.speed_max_mps) << "seed " << seed << " trial " << trial;
    ASSERT_LE(std::abs(n.pitch_rad), a.pitch_limit_rad) << "seed " << seed << " trial " << trial;
    ASSERT_GT(n.yaw_rad, -kPi) << "seed " << seed << " trial " << trial;
    ASSERT_LE(n.yaw_rad, kPi) << "seed " << seed << " trial " << trial;
    ASSERT_LE((n.pos_m - s.pos_m).norm(), a.speed_max_mps * dt + 1e-9)
        << "seed " << seed << " trial " << trial;
  }
}

TEST(Airframe, TableOneDefaultsAndValidation) {
  Airframe a;
  EXPECT_EQ(a.collision_radius_m, 50);
  EXPECT_EQ(a.speed_init_mps, 100);
  EXPECT_EQ(a.accel_up_mps2, 10);
  EXPECT_EQ(a.accel_down_mps2, 40);
  EXPECT_DOUBLE_EQ(a.yaw_rate_max_rps, kPi / 6);
  EXPECT_EQ(a.validate(), "");
  a.speed_min_mps = 400;
  EXPECT_NE(a.validate().find("speed_max_mps"), std::string::npos);
  a = Airframe{};
  a.collision_radius_m = std::nan("");
  EXPECT_NE(a.validate().find("collision_radius_m"), std::string::npos);
  a = Airframe{};
  a.pitch_limit_rad = kPi / 2;
  EXPECT_NE(a.validate().find("pitch_limit_rad"), std::string::npos);
}

}  // namespace
}  // namespace uavsim
