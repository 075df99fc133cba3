// Formation geometry, eq. (7)-(9), and the formation frame's turn limits.
//
// Invariants: body_to_world is a proper rotation of the (forward, left, up) frame at any
// attitude, so slot distances are preserved; a slot to the right of a leader heading north lies
// east of it (the printed B_vf, which is not a rotation, would break the first; the printed
// A_vf with y pointing right would break the second); slot_velocity is the time derivative of
// slot_to_world; at the limit rate every slot's speed stays inside the band.
#include "planner/formation.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <random>

#include "planner/guidance.h"
#include "planner/mission.h"

namespace uavsim {
namespace {

constexpr double kPi = std::numbers::pi;

KinState leader(double pitch, double yaw, Eigen::Vector3d p = {1000, -2000, 800}) {
  KinState k;
  k.pos_m = p;
  k.pitch_rad = pitch;
  k.yaw_rad = yaw;
  k.speed_mps = 160;
  return k;
}

TEST(Formation, SlotRightOfLeaderHeadingNorthLiesEast) {
  const KinState l = leader(0, kPi / 2);
  const Eigen::Vector3d g = slot_to_world(l, {0, 200, 0});
  EXPECT_NEAR(g.x() - l.pos_m.x(), 200, 1e-9);
  EXPECT_NEAR(g.y() - l.pos_m.y(), 0, 1e-9);
  EXPECT_NEAR(g.z() - l.pos_m.z(), 0, 1e-9);
  // forward of a leader heading east is +x; up is +z
  const KinState e = leader(0, 0);
  EXPECT_NEAR((slot_to_world(e, {100, 0, 0}) - e.pos_m - Eigen::Vector3d(100, 0, 0)).norm(), 0,
              1e-9);
  EXPECT_NEAR((slot_to_world(e, {0, 0, 50}) - e.pos_m - Eigen::Vector3d(0, 0, 50)).norm(), 0, 1e-9);
  // a slot ahead of a climbing leader climbs with it (eq. 9's intent)
  const KinState c = leader(0.3, 0);
  EXPECT_NEAR(slot_to_world(c, {100, 0, 0}).z() - c.pos_m.z(), 100 * std::sin(0.3), 1e-9);
}

TEST(Formation, RotationPreservesDistancesAtAnyAttitude) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Matrix3d r = body_to_world(u(rng) * 1.5, u(rng) * kPi);
    // columns (forward, right, up): orthonormal, and a left-handed triple (right = -left)
    EXPECT_LT((r.transpose() * r - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.determinant(), -1.0, 1e-12);
    const Eigen::Vector3d a(u(rng) * 500, u(rng) * 500, u(rng) * 100),
        b(u(rng) * 500, u(rng) * 500, 0);
    const KinState l = leader(u(rng), u(rng) * kPi);
    EXPECT_NEAR((slot_to_world(l, a) - slot_to_world(l, b)).norm(), (a - b).norm(), 1e-9);
    EXPECT_NEAR((slot_to_world(l, a) - l.pos_m).norm(), a.norm(), 1e-9);
  }
}

TEST(Formation, SlotVelocityIsTheDerivativeOfSlotPosition) {
  KinState l = leader(0.2, 1.0);
  l.pitch_rate_rps = 0.1;
  l.yaw_rate_rps = -0.3;
  const Eigen::Vector3d slot(-150, 200, 30);
  const double h = 1e-6;
  KinState a = l, b = l;
  for (KinState* k : {&a, &b}) {
    const double s = k == &a ? -h : h;
    k->pos_m += s * l.speed_mps * heading_vector(l.pitch_rad, l.yaw_rad);
    k->pitch_rad += s * l.pitch_rate_rps;
    k->yaw_rad += s * l.yaw_rate_rps;
  }
  const Eigen::Vector3d numeric = (slot_to_world(b, slot) - slot_to_world(a, slot)) / (2 * h);
  EXPECT_LT((numeric - slot_velocity(l, slot)).norm(), 1e-4);
}

TEST(Formation, NamedShapes) {
  std::vector<Eigen::Vector3d> s;
  ASSERT_EQ(make_slots("v", 4, 200, 45, s), "");
  ASSERT_EQ(s.size(), 4u);
  const double d = 200 * std::sqrt(0.5);
  EXPECT_NEAR((s[0] - Eigen::Vector3d(-d, d, 0)).norm(), 0, 1e-9);   // right, rank 1
  EXPECT_NEAR((s[1] - Eigen::Vector3d(-d, -d, 0)).norm(), 0, 1e-9);  // left, rank 1
  EXPECT_NEAR((s[3] - Eigen::Vector3d(-2 * d, -2 * d, 0)).norm(), 0, 1e-9);
  ASSERT_EQ(make_slots("line_abreast", 2, 150, 45, s), "");
  EXPECT_NEAR((s[1] - Eigen::Vector3d(0, -150, 0)).norm(), 0, 1e-9);
  ASSERT_EQ(make_slots("column", 3, 120, 45, s), "");
  EXPECT_NEAR(s[2].x(), -360, 1e-9);
  ASSERT_EQ(make_slots("echelon_left", 2, 200, 30, s), "");
  EXPECT_LT(s[1].y(), s[0].y());
  EXPECT_LT(s[0].y(), 0);
  ASSERT_EQ(make_slots("diamond", 3, 200, 45, s), "");
  EXPECT_NEAR(min_slot_separation(s), 200, 1e-9);
  EXPECT_NE(make_slots("diamond", 4, 200, 45, s), "");
  EXPECT_NE(make_slots("triangle", 2, 200, 45, s).find("unknown shape"), std::string::npos);
}

TEST(Formation, MinSlotSeparationIncludesTheLeader) {
  EXPECT_NEAR(min_slot_separation({{-30, 40, 0}, {-500, 0, 0}}), 50, 1e-12);
  EXPECT_NEAR(min_slot_separation({{-300, 0, 0}, {-300, 70, 0}}), 70, 1e-12);
}

// brute force: at the returned rate every slot moves within [lo, hi]; a bit faster and one
// does not (unless the cap binds)
TEST(Formation, MaxTurnRateKeepsEverySlotInsideTheSpeedBand) {
  std::vector<Eigen::Vector3d> slots;
  ASSERT_EQ(make_slots("v", 4, 200, 45, slots), "");
  const double v = 160, lo = 120, hi = 280, cap = 0.36;
  const double w = max_formation_turn_rate(slots, v, lo, hi, cap, false);
  EXPECT_GT(w, 0.0);
  auto worst = [&](double omega) {
    double mn = 1e9, mx = 0;
    for (const auto& s : slots)
      for (double sg : {1.0, -1.0}) {
        const double sp =
            std::sqrt(omega * omega * s.x() * s.x() + std::pow(v + omega * sg * s.y(), 2));
        mn = std::min(mn, sp);
        mx = std::max(mx, sp);
      }
    return std::make_pair(mn, mx);
  };
  for (double f = 0; f <= 1.0; f += 0.01) {
    const auto [mn, mx] = worst(f * w);
    EXPECT_GE(mn, lo - 1e-9);
    EXPECT_LE(mx, hi + 1e-9);
  }
  if (w < cap) {
    const auto [mn, mx] = worst(w * 1.01);
    EXPECT_TRUE(mn < lo || mx > hi);
  }
  // a leader alone may turn at the cap
  EXPECT_DOUBLE_EQ(max_formation_turn_rate({}, v, lo, hi, cap, false), cap);
}

TEST(FormationFrame, AdvancesAtItsRates) {
  FormationFrame f;
  f.yaw_rad = 3.1;
  f.yaw_rate_rps = 0.2;
  f.pitch_rate_rps = -0.1;
  const KinState k = f.as_leader({1, 2, 3}, 150, 0.5);
  EXPECT_NEAR(k.yaw_rad, wrap_angle(3.2), 1e-12);
  EXPECT_NEAR(k.pitch_rad, -0.05, 1e-12);
  EXPECT_EQ(k.speed_mps, 150);
}

// Slots in orbit: a V whose leader flies the formation frame (its nearest trend each tick, as a
// quantised autopilot would) along a one-waypoint route, then orbits that waypoint. In straight
// flight every slot is within 20 m of the literal eq. (7) slot of the leader's own attitude; in
// the orbit the angle at the leader between the slot and the literal slot stays within 3 deg.
// The frame's orbit is one the formation can fly: about the loiter radius it lagged the
// leader's tighter turn by up to 15 deg.
TEST(FormationFrame, SlotsInOrbitStayWithinThreeDegreesOfTheLeader) {
  Mission m;
  FormationDef v;
  v.name = "v";
  ASSERT_EQ(make_slots("v", 4, 200, 45, v.slots_body_m), "");
  m.formations = {v};
  m.waypoints_m = {Eigen::Vector3d(8000, 0, 1000)};
  m.cruise_speed_mps = 160;
  m.targets_m.assign(5, std::nullopt);
  const std::vector<Airframe> af(5);
  const FormationLimits lim = FormationLimits::from(m, af);
  std::vector<KinState> u(5, leader(0, 0, {0, 0, 1000}));
  for (int i = 1; i < 5; ++i) u[i].pos_m = slot_to_world(u[0], v.slots_body_m[i - 1]);
  MissionState ms;
  ms.reset(m, u);
  std::vector<Target> tg(5);
  const double dt = 0.1;
  double worst_straight_m = 0, worst_orbit_deg = 0, orbit_s = 0;
  std::optional<double> arrived;
  for (int k = 0; k < 4000; ++k) {
    const double t = k * dt;
    update_mission(m, lim, u, t, dt, ms, tg);
    if (ms.waypoint == 1 && !arrived) arrived = t;
    for (int i = 1; i < 5; ++i) {
      const Eigen::Vector3d lit = slot_to_world(u[0], v.slots_body_m[i - 1]) - u[0].pos_m;
      const Eigen::Vector3d got = tg[i].pos_m - u[0].pos_m;
      if (!arrived && t > 5.0) worst_straight_m = std::max(worst_straight_m, (got - lit).norm());
      // the orbit once the turn onto it is over (30 s after the waypoint)
      if (arrived && t > *arrived + 30.0) {
        const double c = std::clamp(lit.dot(got) / (lit.norm() * got.norm()), -1.0, 1.0);
        worst_orbit_deg = std::max(worst_orbit_deg, std::acos(c) * 180.0 / kPi);
      }
    }
    if (arrived && t > *arrived + 30.0) orbit_s += dt;
    const Trend f = GuidanceController::nearest_trend(af[0], u[0], tg[0].vel_mps, dt);
    u[0] = step(af[0], u[0], f, dt);
    for (int i = 1; i < 5; ++i) u[i].pos_m = tg[i].pos_m;  // wingmen in their slots
  }
  ASSERT_TRUE(arrived.has_value());
  EXPECT_GT(orbit_s, 200.0);  // several orbits were measured
  EXPECT_LE(worst_straight_m, 20.0);
  EXPECT_LE(worst_orbit_deg, 3.0);
}

}  // namespace
}  // namespace uavsim
