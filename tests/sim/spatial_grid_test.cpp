// The neighbour grid (sim/spatial_grid.h) against brute force: every box overlapping a query
// box (every point within a query distance), and no other, whatever the spread of the boxes and
// the cell size.
#include "sim/spatial_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

namespace uavsim {
namespace {

TEST(SpatialGrid, QueriesEqualBruteForce) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 400);
    const double spread = trial % 3 == 0 ? 1e7 : 2e4;  // also absurdly spread out
    std::uniform_real_distribution<double> pos(-spread, spread), half(0, 300), z(0, 3000);
    std::vector<Eigen::Vector3d> lo(n), hi(n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d c(pos(rng), pos(rng), z(rng));
      const Eigen::Vector3d h(half(rng), half(rng), half(rng));
      lo[i] = c - h;
      hi[i] = c + h;
    }
    SpatialGrid g;
    g.build(lo, hi, 500 + 3000.0 * (trial % 4));
    for (int q = 0; q < 50; ++q) {
      const Eigen::Vector3d c(pos(rng), pos(rng), z(rng));
      const Eigen::Vector3d h(5 * half(rng), 5 * half(rng), 5 * half(rng));
      const Eigen::Vector3d qlo = q % 5 == 0 ? lo[rng() % n] : Eigen::Vector3d(c - h);
      const Eigen::Vector3d qhi = q % 5 == 0 ? Eigen::Vector3d(qlo + h) : Eigen::Vector3d(c + h);
      // appended after what the list holds already (here, a marker)
      std::vector<int> got{-7}, want;
      g.query(qlo, qhi, got);
      ASSERT_EQ(got.front(), -7);
      got.erase(got.begin());
      for (int i = 0; i < n; ++i)
        if ((lo[i].array() <= qhi.array()).all() && (hi[i].array() >= qlo.array()).all())
          want.push_back(i);
      SpatialGrid::sort_ids(got);
      ASSERT_EQ(got, want) << "trial " << trial << " query " << q;
    }
  }
}

// query_within: every point within the distance, and no other, with points anywhere inside
// their boxes (a box's corner too) and distances from 0 to beyond the grid
TEST(SpatialGrid, WithinQueriesEqualBruteForce) {
  std::mt19937_64 rng(12);
  int found = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int n = 1 + static_cast<int>(rng() % 400);
    const double spread = trial % 3 == 0 ? 1e7 : 2e4;
    std::uniform_real_distribution<double> pos(-spread, spread), half(0, 300), z(0, 3000), u(0, 1);
    std::vector<Eigen::Vector3d> lo(n), hi(n), pt(n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d c(pos(rng), pos(rng), z(rng));
      const Eigen::Vector3d h(half(rng), half(rng), half(rng));
      lo[i] = c - h;
      hi[i] = c + h;
      pt[i] = i % 7 == 0 ? hi[i] : Eigen::Vector3d(lo[i] + (2 * h).cwiseProduct(Eigen::Vector3d(u(rng), u(rng), u(rng))));
    }
    SpatialGrid g;
    g.build(lo, hi, 500 + 3000.0 * (trial % 4), pt);
    for (int q = 0; q < 50; ++q) {
      const Eigen::Vector3d c = q % 5 == 0 ? pt[rng() % n] : Eigen::Vector3d(pos(rng), pos(rng), z(rng));
      const double r = q % 10 == 0 ? 0.0 : 3000 * u(rng) * (q % 3 == 0 ? 10 : 1);
      std::vector<int> got, want;
      g.query_within(c, r, got);
      for (int i = 0; i < n; ++i)
        if ((pt[i] - c).squaredNorm() <= r * r) want.push_back(i);
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, want) << "trial " << trial << " query " << q;
      found += static_cast<int>(want.size());
    }
  }
  EXPECT_GT(found, 1000);  // the queries found plenty
}

// Boxes anywhere among the finite doubles (a cluster near the origin, others near +-DBL_MAX and
// in between, and one huge box): build must not overflow, and queries stay exact, those far
// beyond the grid and those widened to infinity by the huge box included
TEST(SpatialGrid, ExtremeCoordinatesStayExact) {
  constexpr double kMax = std::numeric_limits<double>::max();
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> near(-2e4, 2e4), u(0, 1), half(0, 300);
  auto far = [&] {  // magnitudes from 1e3 to DBL_MAX, either sign
    const double m = std::min(kMax, std::pow(10.0, 3 + 305.25 * u(rng)));
    return rng() % 2 ? m : -m;
  };
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 2 + static_cast<int>(rng() % 200);
    std::vector<Eigen::Vector3d> lo(n), hi(n), pt(n);
    for (int i = 0; i < n; ++i) {
      Eigen::Vector3d c(near(rng), near(rng), near(rng));
      if (i % 4 == 0) c.x() = far();
      if (i % 5 == 0) c.y() = far();
      if (i == 1) c.head<2>() = Eigen::Vector2d(kMax, -kMax);
      const Eigen::Vector3d h(half(rng), half(rng), half(rng));
      lo[i] = c - h;
      hi[i] = c + h;
      if (trial % 3 == 0 && i == 2) lo[i].head<2>() = Eigen::Vector2d(-kMax, -kMax);  // huge
      pt[i] = 0.5 * lo[i] + 0.5 * hi[i];
    }
    SpatialGrid g;
    g.build(lo, hi, 1000, pt);
    for (int q = 0; q < 60; ++q) {
      const Eigen::Vector3d c =
          q % 3 == 0 ? pt[rng() % n]
                     : Eigen::Vector3d(near(rng), q % 2 ? far() : near(rng), near(rng));
      const Eigen::Vector3d h = Eigen::Vector3d::Constant(q % 7 == 0 ? 1e300 : 2000 * u(rng));
      const Eigen::Vector3d qlo = c - h, qhi = c + h;
      std::vector<int> got, want;
      g.query(qlo, qhi, got);
      for (int i = 0; i < n; ++i)
        if ((lo[i].array() <= qhi.array()).all() && (hi[i].array() >= qlo.array()).all())
          want.push_back(i);
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, want) << "trial " << trial << " query " << q;
      const double r = q % 7 == 0 ? kMax : 3000 * u(rng);
      got.clear();
      want.clear();
      g.query_within(c, r, got);
      for (int i = 0; i < n; ++i)
        if (SpatialGrid::within(pt[i], c, r * r)) want.push_back(i);
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, want) << "trial " << trial << " query_within " << q;
    }
  }
}

// sort_ids is std::sort: short lists in runs (as queries give them) and shuffled, long ones
TEST(SpatialGrid, SortIdsSorts) {
  std::mt19937_64 rng(13);
  for (int trial = 0; trial < 2000; ++trial) {
    const std::size_t n = rng() % (trial % 10 == 0 ? 300 : 70);
    std::vector<int> v(n);
    for (std::size_t i = 0; i < n; ++i) v[i] = static_cast<int>(rng() % 100000);
    if (trial % 2 == 0) {  // ascending runs of a few
      for (std::size_t b = 0; b < n; b += 1 + rng() % 6) std::sort(v.begin() + b, v.begin() + std::min(n, b + 6));
    }
    std::vector<int> want = v;
    std::sort(want.begin(), want.end());
    SpatialGrid::sort_ids(v);
    ASSERT_EQ(v, want) << "trial " << trial;
  }
}

TEST(SpatialGrid, EmptyAndSingle) {
  SpatialGrid g;
  g.build({}, {}, 100);
  std::vector<int> out;
  g.query({-1, -1, -1}, {1, 1, 1}, out);
  EXPECT_TRUE(out.empty());
  const std::vector<Eigen::Vector3d> lo{{0, 0, 0}}, hi{{1, 1, 1}};
  g.build(lo, hi, 100);
  g.query({1, 1, 1}, {2, 2, 2}, out);  // touching counts (inclusive)
  EXPECT_EQ(out, std::vector<int>{0});
}

}  // namespace
}  // namespace uavsim
