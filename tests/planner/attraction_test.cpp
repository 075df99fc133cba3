// planner/attraction.h: the two-lane attraction (SSE2) is the scalar one bit for bit, lane by
// lane, over flight-sized velocities and the edges where it hands back to the scalar code.
#include "planner/attraction.h"

#include <gtest/gtest.h>

#include <bit>
#include <cstdint>
#include <random>

namespace uavsim::attraction {
namespace {

#if defined(__SSE2__)
using lanes::lane;

TEST(Attraction, TwoLanesAreTheScalarBitForBit) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-300, 300), tiny(-1e-6, 1e-6);
  int vector_pairs = 0, handed_back = 0;
  for (int trial = 0; trial < 400000; ++trial) {
    Eigen::Vector3d v[2], vd[2];
    for (int i = 0; i < 2; ++i) {
      v[i] = {u(rng), u(rng), 0.2 * u(rng)};
      vd[i] = {u(rng), u(rng), 0.2 * u(rng)};
      // the edges: an axis-aligned or vertical velocity, a zero one
      switch (trial % 97) {
        case 0: v[i].y() = 0; break;
        case 1: vd[i].x() = 0; break;
        case 2: v[i].x() = tiny(rng); v[i].y() = tiny(rng); break;
        case 3: vd[i].setZero(); break;
        case 4: v[i].x() = v[i].y(); break;
        default: break;
      }
    }
    __m128d hd, nd, out;
    const Lanes w = lanes::load(v[0], v[1]), d = lanes::load(vd[0], vd[1]);
    if (!desired_part2(d, &hd, &nd) || !attraction_sq2(w, d, hd, nd, &out)) {
      ++handed_back;
      continue;
    }
    ++vector_pairs;
    for (int i = 0; i < 2; ++i) {
      const DesiredPart p = desired_part(vd[i]);
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(hd, i)), std::bit_cast<std::uint64_t>(p.hd));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(nd, i)), std::bit_cast<std::uint64_t>(p.nd));
      ASSERT_EQ(std::bit_cast<std::uint64_t>(lane(out, i)),
                std::bit_cast<std::uint64_t>(attraction_sq(v[i], p)))
          << "trial " << trial << " lane " << i;
    }
  }
  EXPECT_GT(vector_pairs, 350000);  // most pairs stay in the vector code
  EXPECT_GT(handed_back, 100);  // the edges were reached, and handed back
}
#endif

}  // namespace
}  // namespace uavsim::attraction
