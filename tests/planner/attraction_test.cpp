// planner/attraction.h: the attraction in lanes, two (SSE2) and four (AVX) at a time, is the
// scalar one bit for bit, lane by lane, over flight-sized velocities and the edges where it
// hands back to the scalar code.
#include "planner/attraction.h"

#include <gtest/gtest.h>

#include "planner/mission.h"

#include <bit>
#include <cstdint>
#include <cmath>
#include <random>

namespace uavsim::attraction {
namespace {

#if defined(__SSE2__)
using lanes::lane;

// a[0 .. W - 1] into the lanes of L, one vector a lane
template <class L>
L first_lanes(const Eigen::Vector3d* a);
template <>
lanes::Lanes first_lanes<lanes::Lanes>(const Eigen::Vector3d* a) {
  return lanes::load(a[0], a[1]);
}
#if defined(__AVX__)
template <>
lanes::Lanes4 first_lanes<lanes::Lanes4>(const Eigen::Vector3d* a) {
  return lanes::load(a[0], a[1], a[2], a[3]);
}
#endif

// a flight-sized end velocity: speed v along pitch th (below the pitch limit) and yaw psi, with
// its level horizontal velocity v (cos psi, sin psi)
struct EndVelocity {
  Eigen::Vector3d v1;
  double hx, hy;
};
EndVelocity end_velocity(double v, double th, double psi) {
  return {v * Eigen::Vector3d(std::cos(th) * std::cos(psi), std::cos(th) * std::sin(psi), std::sin(th)),
          v * std::cos(psi), v * std::sin(psi)};
}

// every lane of W at a time against the scalar, bit for bit: the general form (v_des given) and
// the target area's (v_des towards the goal at the cruise speed)
template <class L>
void lanes_are_the_scalar_bit_for_bit() {
  using V = lanes::VectorOf<L>;
  constexpr int W = sizeof(V) / sizeof(double);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-300, 300), ang(-3.2, 3.2), pitch(-0.5, 0.5),
      speed(20, 200), tiny(-1e-6, 1e-6);
  int vector_groups = 0, handed_back = 0, area_groups = 0, area_back = 0;
  const int trials = 800000 / W;
  for (int trial = 0; trial < trials; ++trial) {
    Eigen::Vector3d v[4], vd[4], d[4];
    double hx[4], hy[4];
    for (int i = 0; i < W; ++i) {
      const EndVelocity e = end_velocity(speed(rng), pitch(rng), ang(rng));
      v[i] = e.v1, hx[i] = e.hx, hy[i] = e.hy;
      vd[i] = {u(rng), u(rng), 0.2 * u(rng)};
      d[i] = {10 * u(rng), 10 * u(rng), u(rng)};
      // the edges, in one lane at a time: an axis-aligned, vertical or zero v_des; a goal
      // straight above, or (all but) reached
      switch ((trial + 31 * i) % 97) {
        case 0: vd[i].y() = 0; break;
        case 1: vd[i].x() = 0; break;
        case 2: vd[i].x() = tiny(rng) * 1e-3; vd[i].y() = tiny(rng) * 1e-3; break;
        case 3: vd[i].setZero(); break;
        case 4: d[i].x() = 0; d[i].y() = 0; break;
        case 5: d[i] = {tiny(rng), tiny(rng), tiny(rng)}; break;
        case 6: d[i].y() = 0; break;
        default: break;
      }
    }
    const L w = first_lanes<L>(v), dl = first_lanes<L>(vd), gl = first_lanes<L>(d);
    const V hxl = lanes::vload<V>(hx), hyl = lanes::vload<V>(hy);
    V hd, nd, out;
    if (!desired_part_lanes(dl, &hd, &nd) || !attraction_sq_lanes(w, hxl, hyl, dl, hd, nd, &out)) {
      ++handed_back;
    } else {
      ++vector_groups;
      for (int i = 0; i < W; ++i) {
        const DesiredPart p = desired_part(vd[i]);
        ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(hd, i)), std::bit_cast<std::uint64_t>(p.hd));
        ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(nd, i)), std::bit_cast<std::uint64_t>(p.nd));
        ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(out, i)),
                  std::bit_cast<std::uint64_t>(attraction_sq(v[i], hx[i], hy[i], p)))
            << W << " lanes, trial " << trial << " lane " << i;
      }
    }
    const double cruise = speed(rng);
    if (!area_attraction_sq_lanes(w, hxl, hyl, gl, cruise, &out)) {
      ++area_back;
      continue;
    }
    ++area_groups;
    for (int i = 0; i < W; ++i)
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(out, i)),
                std::bit_cast<std::uint64_t>(area_attraction_sq(v[i], hx[i], hy[i], d[i], cruise)))
          << W << " lanes, area, trial " << trial << " lane " << i;
  }
  EXPECT_GT(vector_groups, trials * 8 / 10);  // most groups stay in the vector code
  EXPECT_GT(handed_back, 100);  // the edges were reached, and handed back
  EXPECT_GT(area_groups, trials * 8 / 10);
  EXPECT_GT(area_back, 100);
}

// The decomposition from its definition, |h(v1) - h(v_des)|^2 + (v1_z - v_des_z)^2 with
// h(v) = v_h |v| / |v_h| taken literally (roots and quotients in long double): attraction_sq
// and area_attraction_sq, which take h(v1) from the end heading and, for an area, h(v_des)
// from the direction to the goal, agree with it to rounding. The terms are differences of
// velocities of up to ~200 m/s: the bound is relative to their size (|v1|^2 + |v_des|^2).
TEST(Attraction, TheShortcutsAreTheDecompositionToRounding) {
  using LD = long double;
  auto h = [](const Eigen::Vector3d& v, LD& x, LD& y) {
    const LD n = std::sqrt(LD(v.x()) * v.x() + LD(v.y()) * v.y() + LD(v.z()) * v.z());
    const LD nh = std::sqrt(LD(v.x()) * v.x() + LD(v.y()) * v.y());
    x = v.x() * n / nh, y = v.y() * n / nh;
  };
  auto oracle = [&](const Eigen::Vector3d& v1, const Eigen::Vector3d& vd) {
    LD ax, ay, bx, by;
    h(v1, ax, ay);
    h(vd, bx, by);
    const LD dz = LD(v1.z()) - vd.z();
    return (ax - bx) * (ax - bx) + (ay - by) * (ay - by) + dz * dz;
  };
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-300, 300), ang(-3.2, 3.2), pitch(-0.6, 0.6),
      speed(20, 200);
  double worst_general = 0, worst_area = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    const EndVelocity e = end_velocity(speed(rng), pitch(rng), ang(rng));
    const Eigen::Vector3d vd(u(rng), u(rng), 0.2 * u(rng)), d(10 * u(rng), 10 * u(rng), u(rng));
    const double cruise = speed(rng);
    const double scale = e.v1.squaredNorm() + vd.squaredNorm();
    const double g = attraction_sq(e.v1, e.hx, e.hy, desired_part(vd));
    worst_general = std::max(worst_general, double(std::abs(g - oracle(e.v1, vd)) / scale));
    const Eigen::Vector3d vd_area = cruise * d / d.norm();
    const double a = area_attraction_sq(e.v1, e.hx, e.hy, d, cruise);
    worst_area = std::max(worst_area, double(std::abs(a - oracle(e.v1, vd_area)) /
                                             (e.v1.squaredNorm() + cruise * cruise)));
  }
  EXPECT_LT(worst_general, 1e-14);
  EXPECT_LT(worst_area, 1e-14);
  // and the edges the lanes hand back: a v_des with no horizontal part, a goal straight above
  const EndVelocity e = end_velocity(50, 0.2, 1.0);
  EXPECT_EQ(attraction_sq(e.v1, e.hx, e.hy, desired_part({0, 0, 5})),
            (e.v1 - Eigen::Vector3d(0, 0, 5)).squaredNorm());
  EXPECT_EQ(area_attraction_sq(e.v1, e.hx, e.hy, {0, 0, 100}, 40),
            (e.v1 - Eigen::Vector3d(0, 0, 40)).squaredNorm());
  // a goal reached: v_des is the cruise speed due east, as desired_velocity_of<kArea> gives it
  EXPECT_EQ(area_attraction_sq(e.v1, e.hx, e.hy, {1e-7, 0, 0}, 40),
            attraction_sq(e.v1, e.hx, e.hy, desired_part({40, 0, 0})));
}

// the orbit's velocity field (a loiter target's v_des) in lanes against orbit_velocity, bit for
// bit: points inside, on and outside the circle, above and below it (the climb clamped and not),
// and at its centre, where the lanes hand back
template <class L>
void orbit_lanes_are_the_scalar_bit_for_bit() {
  using V = lanes::VectorOf<L>;
  constexpr int W = sizeof(V) / sizeof(double);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  int vector_groups = 0, handed_back = 0;
  const int trials = 200000 / W;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::Vector3d c(1000 * u(rng), 1000 * u(rng), 300 + 100 * u(rng));
    const double radius = 200 + 150 * u(rng), speed = 25 + 5 * u(rng);
    const double gain = 2 + u(rng), climb = 0.3 + 0.2 * u(rng);
    Eigen::Vector3d p[4];
    for (int i = 0; i < W; ++i) {
      p[i] = c + Eigen::Vector3d(2 * radius * u(rng), 2 * radius * u(rng), 60 * u(rng));
      if ((trial + 7 * i) % 211 == 0) p[i].head<2>() = c.head<2>();  // at the centre
    }
    L out;
    const L pl = first_lanes<L>(p);
    if (!orbit_velocity_lanes(c, radius, speed, pl, gain, climb, &out)) {
      ++handed_back;
      continue;
    }
    ++vector_groups;
    for (int i = 0; i < W; ++i) {
      const Eigen::Vector3d want = orbit_velocity(c, radius, speed, p[i], gain, climb);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(out.x, i)), std::bit_cast<std::uint64_t>(want.x()))
          << W << " lanes, trial " << trial << " lane " << i;
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(out.y, i)), std::bit_cast<std::uint64_t>(want.y()));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(out.z, i)), std::bit_cast<std::uint64_t>(want.z()));
    }
  }
  EXPECT_GT(vector_groups, trials * 9 / 10);
  EXPECT_GT(handed_back, 10);
}

TEST(Attraction, TwoLanesAreTheScalarBitForBit) { lanes_are_the_scalar_bit_for_bit<Lanes>(); }
TEST(Attraction, OrbitInTwoLanesIsTheScalarBitForBit) {
  orbit_lanes_are_the_scalar_bit_for_bit<Lanes>();
}
#if defined(__AVX__)
TEST(Attraction, OrbitInFourLanesIsTheScalarBitForBit) {
  orbit_lanes_are_the_scalar_bit_for_bit<lanes::Lanes4>();
}
#endif
#if defined(__AVX__)
TEST(Attraction, FourLanesAreTheScalarBitForBit) {
  lanes_are_the_scalar_bit_for_bit<lanes::Lanes4>();
}
#endif
#endif

}  // namespace
}  // namespace uavsim::attraction
