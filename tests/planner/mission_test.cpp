// The formation manager: events by time and by waypoint, dispersal, arrival and orbit, and the
// formation frame's limits (its turn keeps every slot within the wingmen's speed range and
// acceleration).
#include "planner/mission.h"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "planner/formation.h"

namespace uavsim {
namespace {

Mission v_mission() {
  Mission m;
  FormationDef v;
  v.name = "v";
  make_slots("v", 2, 200, 45, v.slots_body_m);
  m.formations.push_back(v);
  FormationDef col;
  col.name = "column";
  make_slots("column", 2, 250, 45, col.slots_body_m);
  m.formations.push_back(col);
  m.waypoints_m = {{5000, 0, 1000}, {5000, 5000, 1000}};
  m.targets_m = {Eigen::Vector3d(9000, 5000, 1000), Eigen::Vector3d(5000, 9000, 1000),
                 Eigen::Vector3d(1000, 5000, 1000)};
  return m;
}

// a leader at the origin heading east with two wingmen in their V slots, Table 1 airframes
struct Rig {
  Mission m;
  std::vector<Airframe> af = std::vector<Airframe>(3);
  FormationLimits lim;
  std::vector<KinState> u = std::vector<KinState>(3);
  MissionState ms;
  std::vector<Target> t = std::vector<Target>(3);

  explicit Rig(Mission mission) : m(std::move(mission)), lim(FormationLimits::from(m, af)) {
    for (auto& k : u) k.speed_mps = 160;
    u[0].pos_m = {0, 0, 1000};
    for (int i = 1; i < 3; ++i)
      u[i].pos_m = slot_to_world(u[0], m.formations[0].slots_body_m[i - 1]);
    ms.reset(m, u);
  }
  void update(double t_s, double dt_s = 0.1) { update_mission(m, lim, u, t_s, dt_s, ms, t); }
};

TEST(Mission, SlotsFollowEq7AndAssemblyIsDetected) {
  Rig r(v_mission());
  auto [t, u, ms] = std::tie(r.t, r.u, r.ms);
  r.update(0.0);
  EXPECT_EQ(t[0].kind, Target::Kind::kVelocity);
  EXPECT_EQ(t[1].kind, Target::Kind::kSlot);
  EXPECT_LT((t[1].pos_m - u[1].pos_m).norm(), 1e-9);
  EXPECT_TRUE(ms.assembled);
  EXPECT_EQ(ms.phase[2], Phase::kFormation);
}

TEST(Mission, EventsFireByTimeAndByWaypointThenDispersalAndOrbit) {
  Mission m = v_mission();
  MissionEvent change;
  change.at_time_s = 10.0;
  change.action = MissionEvent::Action::kFormation;
  change.formation = 1;
  MissionEvent disperse;
  disperse.at_waypoint = 0;
  disperse.action = MissionEvent::Action::kDisperse;
  m.events = {change, disperse};
  Rig r(m);
  auto [t, u, ms] = std::tie(r.t, r.u, r.ms);
  r.update(9.9);
  EXPECT_EQ(ms.formation, 0);
  r.update(10.0);
  EXPECT_EQ(ms.formation, 1);
  EXPECT_FALSE(ms.assembled);  // the wingmen must re-assemble into the column
  EXPECT_EQ(ms.phase[1], Phase::kAssemble);
  // the leader reaches waypoint 0: the group disperses to its own target areas
  u[0].pos_m = {4900, 0, 1000};
  r.update(40.0);
  EXPECT_TRUE(ms.dispersed);
  EXPECT_EQ(t[2].kind, Target::Kind::kArea);
  EXPECT_EQ(t[2].pos_m, *m.targets_m[2]);
  // arrival: within arrival_radius_m, then orbit
  u[2].pos_m = *m.targets_m[2] + Eigen::Vector3d(100, 0, 0);
  r.update(80.0);
  EXPECT_EQ(ms.phase[2], Phase::kLoiter);
  EXPECT_EQ(t[2].kind, Target::Kind::kLoiter);
  EXPECT_EQ(ms.arrival_time_s[2], 80.0);
  EXPECT_EQ(ms.phase[1], Phase::kDisperse);
}

TEST(Mission, WithoutFormationEveryoneDispersesAtOnce) {
  Mission m = v_mission();
  m.formations.clear();
  std::vector<KinState> u(3);
  MissionState ms;
  ms.reset(m, u);
  EXPECT_TRUE(ms.dispersed);
  EXPECT_EQ(ms.phase[0], Phase::kDisperse);
}

// The frame, asked to turn through 90 degrees, never turns faster than the slot speed band
// allows, and changes its rate slowly enough that no slot accelerates beyond the limit.
TEST(FormationFrame, TurnsWithinTheSlotSpeedBandAndAccelerationLimit) {
  Mission m = v_mission();
  m.waypoints_m = {{0, 20000, 1000}};  // due north of a leader heading east
  Rig r(m);
  auto [t, u, ms, lim] = std::tie(r.t, r.u, r.ms, r.lim);
  const double dt = 0.1;
  std::vector<double> prev_speed(3, -1);
  double max_rate = 0;
  for (int k = 0; k < 600; ++k) {
    r.update(k * dt, dt);
    max_rate = std::max(max_rate, std::abs(ms.frame.yaw_rate_rps));
    for (int i = 1; i < 3; ++i) {
      const double sp = t[i].vel_mps.norm();
      ASSERT_GE(sp, lim.speed_lo_mps - 1e-6) << "tick " << k;
      ASSERT_LE(sp, lim.speed_hi_mps + 1e-6) << "tick " << k;
      if (prev_speed[i] >= 0) {
        ASSERT_LE(std::abs(sp - prev_speed[i]) / dt, lim.accel_mps2 * 1.05 + 1e-6) << "tick " << k;
      }
      prev_speed[i] = sp;
    }
    // the leader flies the frame exactly in this test
    const KinState next = ms.frame.as_leader(u[0].pos_m, 160, dt);
    u[0].pos_m += 160 * dt * heading_vector(next.pitch_rad, next.yaw_rad);
    u[0].yaw_rad = next.yaw_rad;
  }
  EXPECT_GT(max_rate, 0.05);  // it did turn
  EXPECT_NEAR(ms.frame.yaw_rad, std::atan2(20000 - u[0].pos_m.y(), -u[0].pos_m.x()), 0.05);
}

TEST(Mission, OrbitFieldCirculatesCounterClockwiseOntoTheCircle) {
  const Eigen::Vector3d c(0, 0, 1000);
  // on the circle east of the centre: tangent points north
  const Eigen::Vector3d v = orbit_velocity(c, 600, 160, {600, 0, 1000}, 2.0, 0.3);
  EXPECT_NEAR(v.x(), 0, 1e-9);
  EXPECT_NEAR(v.y(), 160, 1e-9);
  // far outside: mostly inward; below the orbit: climbing; speed kept
  const Eigen::Vector3d w = orbit_velocity(c, 600, 160, {6000, 0, 800}, 2.0, 0.3);
  EXPECT_LT(w.x(), -100);
  EXPECT_GT(w.z(), 0);
  EXPECT_NEAR(w.norm(), 160, 1e-9);
}

}  // namespace
}  // namespace uavsim

namespace uavsim {
namespace {

TEST(Phase, NamesRoundTripAndOthersAreRefused) {
  for (Phase p : {Phase::kAssemble, Phase::kFormation, Phase::kDisperse, Phase::kLoiter}) {
    Phase back = Phase::kLoiter == p ? Phase::kAssemble : Phase::kLoiter;
    ASSERT_TRUE(parse_phase(phase_name(p), &back));
    EXPECT_EQ(back, p);
  }
  Phase x = Phase::kFormation;
  EXPECT_FALSE(parse_phase("Formation", &x));
  EXPECT_FALSE(parse_phase("", &x));
  EXPECT_EQ(x, Phase::kFormation);  // untouched on failure
}

}  // namespace
}  // namespace uavsim
