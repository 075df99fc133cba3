// The traditional point-mass model: any turn at once, straight-line motion, speed bounded.
#include "models/pointmass.h"

#include <gtest/gtest.h>

#include <numbers>

namespace uavsim {
namespace {

TEST(PointMass, TurnsThroughAnyAngleInOneTickAndReportsTheEffectiveRate) {
  const Airframe a;
  KinState s;
  s.speed_mps = 150;
  s.yaw_rad = 0;
  const KinState n = step_pointmass(a, s, Eigen::Vector3d(-150, 0, 0), 0.1);  // reverse
  EXPECT_NEAR(n.pos_m.x(), -15.0, 1e-12);
  EXPECT_NEAR(std::abs(n.yaw_rad), std::numbers::pi, 1e-12);
  EXPECT_NEAR(std::abs(n.yaw_rate_rps), std::numbers::pi / 0.1, 1e-9);  // far beyond pi/6
}

TEST(PointMass, SpeedIsClampedToTheRange) {
  const Airframe a;
  KinState s;
  s.speed_mps = 150;
  EXPECT_NEAR(step_pointmass(a, s, Eigen::Vector3d(1000, 0, 0), 0.1).speed_mps, 300, 1e-12);
  EXPECT_NEAR(step_pointmass(a, s, Eigen::Vector3d(0, 10, 0), 0.1).speed_mps, 100, 1e-12);
  // a zero command keeps the heading at the current speed
  const KinState n = step_pointmass(a, s, Eigen::Vector3d::Zero(), 1.0);
  EXPECT_NEAR(n.pos_m.x(), 150, 1e-12);
}

}  // namespace
}  // namespace uavsim
