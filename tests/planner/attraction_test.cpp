// planner/attraction.h: the attraction in lanes, two (SSE2) and four (AVX) at a time, is the
// scalar one bit for bit, lane by lane, over flight-sized velocities and the edges where it
// hands back to the scalar code.
#include "planner/attraction.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>

namespace uavsim::attraction {
namespace {

#if defined(__SSE2__)
using lanes::lane;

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
    L w, d;
    const std::size_t ix[4] = {0, 1, 2, 3};
    lanes::gather(v, ix, &w);
    lanes::gather(vd, ix, &d);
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

TEST(Attraction, TwoLanesAreTheScalarBitForBit) { lanes_are_the_scalar_bit_for_bit<Lanes>(); }
#if defined(__AVX__)
TEST(Attraction, FourLanesAreTheScalarBitForBit) {
  lanes_are_the_scalar_bit_for_bit<lanes::Lanes4>();
}
#endif
#endif

}  // namespace
}  // namespace uavsim::attraction
