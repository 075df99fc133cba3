// The collision world: contacts against analytic distances, heightfield clearance against the
// analytic height of the same triangulation, neighbour bounds refreshed by sync().
#include "sim/world.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "test_util.h"

namespace uavsim {
namespace {

std::string two_uavs(double dx, const std::string& extra = "") {
  return R"({"uavs": [{"id": "a", "position_m": [0, 0, 1000], "target_m": [0, 0, 0]},
      {"id": "b", "target_m": [0, 0, 0], "position_m": [)" +
         std::to_string(dx) + R"(, 0, 1000]}])" + extra + "}";
}

std::vector<KinState> states_of(const Scene& s) {
  std::vector<KinState> k;
  for (const auto& u : s.uavs) k.push_back(u.initial);
  return k;
}

// UAV pairs are the tick loop's continuous test; the world offers the candidates: every pair
// whose swept bounds come within the watch distance per axis, and no other
TEST(BulletWorld, PairsWithinAreExactlyTheBoundsWithinTheWatchDistance) {
  const Scene s = test::scene_from(two_uavs(500));
  BulletWorld w(s, 2000);
  auto k = states_of(s);
  std::vector<std::pair<int, int>> pairs;
  for (double d : {150.0, 300.0, 301.0, 2000.0}) {
    auto before = k;
    k[1].pos_m.x() = d;
    w.sync(k, k);  // no motion: bounds are the spheres (radius 50)
    w.pairs_within(200, pairs);
    // gap between the spheres' bounds: d - 100; a pair when it is <= 200
    EXPECT_EQ(pairs.size(), d - 100 <= 200 ? 1u : 0u) << "at " << d << " m";
  }
}

TEST(BulletWorld, BroadphaseFollowsMovedSpheres) {
  const Scene s = test::scene_from(two_uavs(500));
  BulletWorld w(s, 2000);
  auto k = states_of(s);
  std::vector<int> found;
  w.uavs_in_box({4900, -10, 990}, {5100, 10, 1010}, found);
  EXPECT_TRUE(found.empty());
  auto before = k;
  k[1].pos_m.x() = 5000;  // setWorldTransform alone would leave the old bounds in the tree
  w.sync(before, k);
  found.clear();
  w.uavs_in_box({4900 + 50, -10, 990}, {5100, 10, 1010}, found);
  ASSERT_EQ(found.size(), 1u);  // the swept bounds reach from 500 to 5000 m this tick
  EXPECT_EQ(found[0], 1);
  before = k;
  w.sync(before, k);  // a tick without motion: the bounds shrink to the sphere
  found.clear();
  w.uavs_in_box({-60, -10, 990}, {60, 10, 1010}, found);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0], 0);
  found.clear();
  w.uavs_in_box({4900, -10, 990}, {5100, 10, 1010}, found);
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0], 1);
}

TEST(BulletWorld, HeightfieldClearanceMatchesAnalyticTriangulation) {
  const test::TempDir dir;
  // a rough 33 x 17 grid so the triangle split matters
  test::write_png16(dir / "hm.png", 33, 17, [](unsigned c, unsigned r) {
    return static_cast<unsigned>((c * 7919u + r * 104729u + c * r * 31u) % 65536u);
  });
  const std::string json =
      R"({"terrain": {"heightmap": ")" + (dir / "hm.png").string() +
      R"(", "origin_m": [-1000, 500], "size_m": [3200, 1600], "height_min_m": 100,
      "height_max_m": 700}, "uavs": [{"id": "a", "position_m": [0, 0, 3000], "target_m": [0, 0, 0]}]})";
  const Scene s = test::scene_from(json);
  ASSERT_TRUE(s.heightmap.has_value());
  BulletWorld w(s, 2000);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-999, 2199), uy(501, 2099);
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d p(ux(rng), uy(rng), 900 + 500 * (k % 3));
    const double h = s.heightmap->height_at(p.x(), p.y());
    ASSERT_NEAR(w.height_above_terrain(p), p.z() - h, 1e-6) << "at " << p.transpose();
    // below the surface the clearance is negative, not missing
    ASSERT_NEAR(w.height_above_terrain({p.x(), p.y(), h - 40}), -40, 1e-6);
  }
  // outside the map there is no terrain
  EXPECT_TRUE(std::isinf(w.height_above_terrain({-5000, 0, 500})));
  // corners: grid samples exactly (row 0 of the PNG is the north edge)
  const Heightmap& hm = *s.heightmap;
  EXPECT_NEAR(hm.height_at(-1000, 2100), 100 + 600 * (0 / 65535.0), 1e-9);
  EXPECT_NEAR(hm.at(0, hm.ny - 1), 100.0, 1e-9);  // pixel (0, 0): grey 0
}

TEST(BulletWorld, TerrainAndObstacleContactsOfSpheres) {
  const test::TempDir dir;
  // a plateau 400 m high (grey 65535) with one corner at 0, so the PNG is not constant
  test::write_png16(dir / "flat.png", 5, 5,
                    [](unsigned c, unsigned r) { return c == 0 && r == 0 ? 0u : 65535u; });
  const std::string json = R"({"terrain": {"heightmap": ")" + (dir / "flat.png").string() +
                           R"(", "size_m": [4000, 4000], "height_max_m": 400},
      "obstacles": [{"type": "cylinder", "center_m": [3000, 3000], "radius_m": 100, "z_max_m": 2000}],
      "uavs": [{"id": "a", "position_m": [1000, 1000, 1000], "target_m": [0, 0, 0]},
                {"id": "b", "position_m": [2000, 2000, 1000], "target_m": [0, 0, 0]}]})";
  const Scene s = test::scene_from(json);
  BulletWorld w(s, 2000);
  auto k = states_of(s), before = k;
  k[0].pos_m.z() = 440;                   // 40 m above ground, radius 50: touching
  k[1].pos_m = {3000 - 140, 3000, 1000};  // 40 m from the cylinder's surface: touching
  w.sync(before, k);
  ContactReport c;
  w.detect(before, k, c);
  ASSERT_EQ(c.terrain.size(), 1u);
  EXPECT_EQ(c.terrain[0], 0);
  ASSERT_EQ(c.obstacles.size(), 1u);
  EXPECT_EQ(c.obstacles[0], std::make_pair(1, 0));
  // a fast dive straight through the ground within one tick is caught by the sweep
  before = states_of(s);
  k = before;
  k[0].pos_m.z() =
      -300;  // 1000 m down to 700 m below the plateau in one tick: only the sweep sees it
  k[1] = before[1];
  w.sync(before, k);
  w.detect(before, k, c);
  ASSERT_EQ(c.terrain.size(), 1u);
}

}  // namespace
}  // namespace uavsim
