// planner/attraction.h: the attraction in lanes, two (SSE2) and four (AVX) at a time, is the
// scalar one bit for bit, lane by lane, over flight-sized velocities and the edges where it
// hands back to the scalar code.
#include "planner/attraction.h"

#include <gtest/gtest.h>

#include "planner/mission.h"

#include <bit>
#include <cstdint>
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

// every lane of W at a time against the scalar, bit for bit
template <class L>
void lanes_are_the_scalar_bit_for_bit() {
  using V = lanes::VectorOf<L>;
  constexpr int W = sizeof(V) / sizeof(double);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-300, 300), tiny(-1e-6, 1e-6);
  int vector_groups = 0, handed_back = 0;
  const int trials = 800000 / W;
  for (int trial = 0; trial < trials; ++trial) {
    Eigen::Vector3d v[4], vd[4];
    for (int i = 0; i < W; ++i) {
      v[i] = {u(rng), u(rng), 0.2 * u(rng)};
      vd[i] = {u(rng), u(rng), 0.2 * u(rng)};
      // the edges, in one lane at a time: an axis-aligned or vertical velocity, a zero one
      switch ((trial + 31 * i) % 97) {
        case 0: v[i].y() = 0; break;
        case 1: vd[i].x() = 0; break;
        case 2: v[i].x() = tiny(rng); v[i].y() = tiny(rng); break;
        case 3: vd[i].setZero(); break;
        case 4: v[i].x() = v[i].y(); break;
        default: break;
      }
    }
    V hd, nd, out;
    const L w = first_lanes<L>(v), d = first_lanes<L>(vd);
    if (!desired_part_lanes(d, &hd, &nd) || !attraction_sq_lanes(w, d, hd, nd, &out)) {
      ++handed_back;
      continue;
    }
    ++vector_groups;
    for (int i = 0; i < W; ++i) {
      const DesiredPart p = desired_part(vd[i]);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(hd, i)), std::bit_cast<std::uint64_t>(p.hd));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(nd, i)), std::bit_cast<std::uint64_t>(p.nd));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(out, i)),
                std::bit_cast<std::uint64_t>(attraction_sq(v[i], p)))
          << W << " lanes, trial " << trial << " lane " << i;
    }
  }
  EXPECT_GT(vector_groups, trials * 8 / 10);  // most groups stay in the vector code
  EXPECT_GT(handed_back, 100);  // the edges were reached, and handed back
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
