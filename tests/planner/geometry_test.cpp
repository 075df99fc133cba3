#include "planner/geometry.h"

#include <gtest/gtest.h>

#include <array>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>

namespace uavsim {
namespace {

TEST(Geometry, ClosestApproachOfAHeadOnPassBetweenSamples) {
  // 300 m/s each, 0.1 s tick, passing 99 m apart: both ends are 60+ m apart in x, the pass is not
  double s = -1;
  const double d = closest_approach({-30, 0, 0}, {30, 0, 0}, {30, 99, 0}, {-30, 99, 0}, &s);
  EXPECT_NEAR(d, 99.0, 1e-12);
  EXPECT_NEAR(s, 0.5, 1e-12);
  // parallel motion: the distance is constant, the earliest time is reported
  EXPECT_NEAR(closest_approach({0, 0, 0}, {10, 0, 0}, {0, 5, 0}, {10, 5, 0}, &s), 5.0, 1e-12);
  EXPECT_EQ(s, 0.0);
  // separating: the start is closest
  EXPECT_NEAR(closest_approach({0, 0, 0}, {-10, 0, 0}, {1, 0, 0}, {11, 0, 0}, &s), 1.0, 1e-12);
}

TEST(Geometry, SignedDistances) {
  Obstacle s{Obstacle::Type::kSphere, {0, 0, 0}, 100};
  EXPECT_NEAR(signed_distance(s, {300, 0, 0}), 200, 1e-12);
  EXPECT_NEAR(signed_distance(s, {50, 0, 0}), -50, 1e-12);
  Obstacle b;
  b.type = Obstacle::Type::kBox;
  b.half_extents_m = {10, 20, 30};
  EXPECT_NEAR(signed_distance(b, {13, 24, 0}), 5, 1e-12);
  EXPECT_NEAR(signed_distance(b, {0, 0, 25}), -5, 1e-12);
  Obstacle c;
  c.type = Obstacle::Type::kCylinder;
  c.center_m = {100, 0, 0};
  c.radius_m = 50;
  c.z_min_m = 0;
  c.z_max_m = 500;
  EXPECT_NEAR(signed_distance(c, {100, 80, 250}), 30, 1e-12);
  EXPECT_NEAR(signed_distance(c, {100, 0, 540}), 40, 1e-12);
  EXPECT_NEAR(signed_distance(c, {100, 0, 250}), -50, 1e-12);
  EXPECT_NEAR(c.hi().z(), 500, 0);
  EXPECT_NEAR(c.lo().x(), 50, 0);
}

}  // namespace
}  // namespace uavsim

namespace uavsim {
namespace {

// hypot_fast is libm's hypot bit for bit: over flight-sized values (velocities, offsets), over
// every exponent where it does its own arithmetic, at the branch between its two corrections
// (h = 2 lo) and where it hands over to libm (zero, subnormal, huge, infinite, NaN)
TEST(Geometry, HypotFastIsLibmHypotBitForBit) {
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> flight(-400.0, 400.0), unit(0.5, 1.0);
  std::uniform_int_distribution<int> exponent(-470, 520), sign(0, 1);
  auto same = [](double x, double y) {
    const double want = std::hypot(x, y), got = hypot_fast(x, y);
    if (std::isnan(want)) return std::isnan(got);
    return std::bit_cast<std::uint64_t>(want) == std::bit_cast<std::uint64_t>(got);
  };
  std::size_t mismatches = 0;
  for (int k = 0; k < 400000; ++k) {
    double x, y;
    switch (k % 4) {
      case 0:  // flight-sized
        x = flight(rng);
        y = flight(rng);
        break;
      case 1:  // any exponent, either sign
        x = std::ldexp(unit(rng), exponent(rng)) * (sign(rng) ? 1 : -1);
        y = std::ldexp(unit(rng), exponent(rng)) * (sign(rng) ? 1 : -1);
        break;
      case 2:  // similar magnitudes: the h <= 2 lo branch and its edge
        x = flight(rng);
        y = x * (0.5 + 0.02 * unit(rng)) + 1e-13 * flight(rng);
        break;
      default:  // one tiny beside one ordinary
        x = flight(rng);
        y = std::ldexp(flight(rng), -40);
    }
    if (!same(x, y)) ++mismatches;
  }
  EXPECT_EQ(mismatches, 0u);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  for (double x : {0.0, -0.0, 1e-320, 0x1p-459, 0x1p-460, 0x1p511, 0x1p512, 1e308, 3.0, inf, -inf,
                   nan})
    for (double y : {0.0, -0.0, 5e-324, 0x1p-459, 4.0, 0x1p511, 1e308, inf, nan})
      EXPECT_TRUE(same(x, y)) << x << ", " << y;
}

#if defined(__SSE2__)
// The two-lane segment distances (planner/geometry.h, SSE2) are the scalar ones bit for bit in
// each lane: over flight-sized segments, and where the scalar branches (a zero-length segment,
// two points moving in parallel, the closest point at either end or inside)
TEST(Geometry, TwoLaneSegmentDistancesAreTheScalarBitForBit) {
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> u(-2000.0, 2000.0), step(-150.0, 150.0);
  auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  using lanes::lane;
  std::size_t mismatches = 0, clamped_low = 0, clamped_high = 0, inside = 0;
  for (int k = 0; k < 200000; ++k) {
    Eigen::Vector3d p[2], a0[2], a1[2], b0[2], b1[2];
    for (int i = 0; i < 2; ++i) {
      p[i] = {u(rng), u(rng), 0.2 * u(rng)};
      a0[i] = {u(rng), u(rng), 0.2 * u(rng)};
      b0[i] = a0[i] + Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 0.05 * u(rng));
      a1[i] = a0[i] + Eigen::Vector3d(step(rng), step(rng), 0.2 * step(rng));
      b1[i] = b0[i] + Eigen::Vector3d(step(rng), step(rng), 0.2 * step(rng));
      switch ((k + i) % 29) {
        case 0: a1[i] = a0[i]; break;                   // a zero-length segment
        case 1: b1[i] = b0[i] + (a1[i] - a0[i]); break;  // moving in parallel
        case 2: p[i] = a0[i]; break;                    // the point on the segment's start
        case 3: p[i] = a1[i]; break;
        case 4: p[i] = 0.5 * (a0[i] + a1[i]); break;
        default: break;
      }
      const Eigen::Vector3d ab = a1[i] - a0[i];
      const double t = (p[i] - a0[i]).dot(ab) / ab.squaredNorm();
      (t < 0 ? clamped_low : t > 1 ? clamped_high : inside) += 1;
    }
    const __m128d seg = point_segment_distance2(lanes::load(p[0], p[1]), lanes::load(a0[0], a0[1]),
                                                lanes::load(a1[0], a1[1]));
    const __m128d app = closest_approach_sq_lanes(lanes::load(a0[0], a0[1]), lanes::load(a1[0], a1[1]),
                                                  lanes::load(b0[0], b0[1]), lanes::load(b1[0], b1[1]));
    for (int i = 0; i < 2; ++i) {
      mismatches += bits(lane(seg, i)) != bits(point_segment_distance(p[i], a0[i], a1[i]));
      mismatches += bits(lane(app, i)) != bits(closest_approach_sq(a0[i], a1[i], b0[i], b1[i]));
    }
  }
  EXPECT_EQ(mismatches, 0u);
  // every branch of the scalar was exercised
  EXPECT_GT(clamped_low, 10000u);
  EXPECT_GT(clamped_high, 10000u);
  EXPECT_GT(inside, 10000u);
}

// path_rows: sample k's x, y and z at k, kPathRow + k and 2 kPathRow + k, and sample n again in
// the kPathRowPad entries after it, for every n the rows hold (the AVX transposes four samples
// at a time, the rest one at a time)
TEST(Geometry, PathRowsLayOutEverySampleAndThePad) {
  for (int n = 0; n <= static_cast<int>(kPathRowSamples); ++n) {
    Eigen::Vector3d p[kPathRowSamples + 1];
    for (int k = 0; k <= n; ++k) p[k] = {1000.0 + k, 2000.0 + k, 3000.0 + k};
    std::array<double, 3 * kPathRow> rows;
    rows.fill(-1.0);
    path_rows(p, n, rows.data());
    const auto m = static_cast<std::size_t>(n);
    for (std::size_t k = 0; k <= m + kPathRowPad; ++k) {
      const Eigen::Vector3d& want = p[std::min(k, m)];
      ASSERT_EQ(rows[k], want.x()) << "n " << n << " k " << k;
      ASSERT_EQ(rows[kPathRow + k], want.y()) << "n " << n << " k " << k;
      ASSERT_EQ(rows[2 * kPathRow + k], want.z()) << "n " << n << " k " << k;
    }
    for (std::size_t k = m + kPathRowPad + 1; k < kPathRow; ++k) ASSERT_EQ(rows[k], -1.0);
  }
}

// path_approach_sq (every segment in lanes) against the scalar rule it stands for: the least
// closest_approach_sq over segments 1 .. n, the first one's only where the pair closes (s > 0)
// and its end where it does not, bit for bit, for every n up to the rows' room
TEST(Geometry, PathApproachInLanesIsTheScalarBitForBit) {
  std::mt19937_64 rng(20261219);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto bits = [](double x) { return std::bit_cast<std::uint64_t>(x); };
  int first_closing = 0, first_opening = 0, later_least = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    const int n = 1 + trial % static_cast<int>(kPathRowSamples);
    Eigen::Vector3d a[kPathRowSamples + 1], b[kPathRowSamples + 1];
    a[0] = {500 * u(rng), 500 * u(rng), 50 * u(rng)};
    b[0] = a[0] + Eigen::Vector3d(300 * u(rng), 300 * u(rng), 30 * u(rng));
    const Eigen::Vector3d va(80 * u(rng), 80 * u(rng), 5 * u(rng)), vb(80 * u(rng), 80 * u(rng), 5 * u(rng));
    for (int k = 1; k <= n; ++k) {
      a[k] = a[k - 1] + va + Eigen::Vector3d(10 * u(rng), 10 * u(rng), u(rng));
      b[k] = trial % 17 == 0 ? b[k - 1] : Eigen::Vector3d(b[k - 1] + vb);  // also a still one
    }
    if (trial % 23 == 0) a[1] = a[0];  // a zero-length first segment
    std::array<double, 3 * kPathRow> ra, rb;
    path_rows(a, n, ra.data());
    path_rows(b, n, rb.data());
    // the scalar rule
    const Eigen::Vector3d d0 = a[0] - b[0], dd = (a[1] - b[1]) - d0;
    const double dd2 = dd.squaredNorm();
    const double s0 = dd2 > 0 ? std::clamp(-d0.dot(dd) / dd2, 0.0, 1.0) : 0.0;
    double want = s0 > 0 ? (d0 + s0 * dd).squaredNorm() : (d0 + dd).squaredNorm();
    ++(s0 > 0 ? first_closing : first_opening);
    const double first = want;
    for (int k = 2; k <= n; ++k) want = std::min(want, closest_approach_sq(a[k - 1], a[k], b[k - 1], b[k]));
    later_least += want < first;
    ASSERT_EQ(bits(path_approach_sq(ra.data(), rb.data(), n)), bits(want)) << "trial " << trial << " n " << n;
    // fewer segments than the rows hold: only the first m count
    const int m = (n + 1) / 2;
    double want_m = first;
    for (int k = 2; k <= m; ++k) want_m = std::min(want_m, closest_approach_sq(a[k - 1], a[k], b[k - 1], b[k]));
    ASSERT_EQ(bits(path_approach_sq(ra.data(), rb.data(), m)), bits(want_m)) << "trial " << trial;
  }
  EXPECT_GT(first_closing, 1000);
  EXPECT_GT(first_opening, 1000);
  EXPECT_GT(later_least, 1000);
}
#endif

}  // namespace
}  // namespace uavsim
