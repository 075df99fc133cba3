#include "planner/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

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
