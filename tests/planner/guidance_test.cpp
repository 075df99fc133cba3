// The guidance law's mapping to the nearest trend (planner/guidance.h): analytic cases.
#include "planner/guidance.h"

#include <gtest/gtest.h>

#include <numbers>

namespace uavsim {
namespace {

KinState level(double yaw_deg, double v = 160) {
  KinState k;
  k.pos_m = {0, 0, 1000};
  k.yaw_rad = yaw_deg * std::numbers::pi / 180;
  k.speed_mps = v;
  return k;
}

TEST(Guidance, NearestTrendTurnsTowardTheDesiredHeadingOnlyBeyondHalfAStep) {
  const Airframe a;  // a_psi = pi/6: one tick of 0.1 s turns 3 degrees
  const double dt = 0.1;
  auto f = [&](double yaw_deg, const Eigen::Vector3d& v) {
    return GuidanceController::nearest_trend(a, level(yaw_deg), v, dt);
  };
  EXPECT_EQ(f(0, {160, 0, 0}), (Trend{0, 0, 0}));
  EXPECT_EQ(f(0, {0, 160, 0}).f_yaw, 1);   // north of an east-bound UAV: turn left (+yaw)
  EXPECT_EQ(f(0, {0, -160, 0}).f_yaw, -1);
  // 1 degree off is within half a 3-degree step: hold; 2 degrees is beyond it
  const double d1 = std::numbers::pi / 180, d2 = 2 * d1;
  EXPECT_EQ(f(0, {160 * std::cos(d1), 160 * std::sin(d1), 0}).f_yaw, 0);
  EXPECT_EQ(f(0, {160 * std::cos(d2), 160 * std::sin(d2), 0}).f_yaw, 1);
  // the short way round across +-180
  EXPECT_EQ(f(179, {-160, -10, 0}).f_yaw, 1);
  // climb, and speed: accelerate only beyond half of a_up * dt (0.5 m/s), brake beyond 2 m/s
  EXPECT_EQ(f(0, {160, 0, 40}).f_pitch, 1);
  EXPECT_EQ(f(0, {160.4, 0, 0}).f_l, 0);
  EXPECT_EQ(f(0, {161, 0, 0}).f_l, 1);
  EXPECT_EQ(f(0, {158.5, 0, 0}).f_l, 0);
  EXPECT_EQ(f(0, {157, 0, 0}).f_l, -1);
  // a desired speed beyond the airframe's range asks for its bound only
  EXPECT_EQ(GuidanceController::nearest_trend(a, level(0, 300), {900, 0, 0}, dt).f_l, 0);
}

TEST(Guidance, PushesAwayFromATeammateInsideItsSafetyDistance) {
  GuidanceController g;
  ControllerSetup setup;
  setup.uavs = 2;
  setup.max_speed_mps = 300;
  setup.max_radius_m = 50;
  g.reset(setup);
  const Airframe a;
  KinState me = level(0), other = level(180);
  other.pos_m = {0, 120, 1000};  // 120 m to the north (left), inside 50 + 50 + 100 m
  Observation obs;
  obs.state = &me;
  obs.airframe = &a;
  obs.target.kind = Target::Kind::kVelocity;
  obs.target.vel_mps = {160, 0, 0};
  Teammate t{1, &other, &a, other.speed_mps * heading_vector(other.pitch_rad, other.yaw_rad),
             nullptr, false, true};
  obs.teammates = std::span<const Teammate>(&t, 1);
  EXPECT_EQ(g.decide(obs).command.f.f_yaw, -1) << "turn right, away from it";
  t.avoid = false;  // not one it must avoid: straight on
  EXPECT_EQ(g.decide(obs).command.f, (Trend{0, 0, 0}));
}

}  // namespace
}  // namespace uavsim
