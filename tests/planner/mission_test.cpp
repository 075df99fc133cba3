// The formation manager: events by time and by waypoint, dispersal, arrival and orbit, and the
// formation frame's limits (its turn keeps every slot within the wingmen's speed range and
// acceleration).
#include "planner/mission.h"

#include <gtest/gtest.h>

#include <cmath>
#include <tuple>
#include <vector>

#include "planner/assignment.h"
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

// n UAVs with Table 1 airframes: a leader at the origin heading east and n - 1 wingmen in the
// slots of the mission's first formation, all at 160 m/s; rank: the priority order (default:
// by index)
struct Rig {
  Mission m;
  std::vector<Airframe> af;
  FormationLimits lim;
  std::vector<KinState> u;
  MissionState ms;
  std::vector<Target> t;

  Rig(Mission mission, std::size_t n, std::vector<int> rank = {})
      : m(std::move(mission)), af(n), lim(FormationLimits::from(m, af)), u(n), t(n) {
    for (auto& k : u) k.speed_mps = 160;
    u[0].pos_m = {0, 0, 1000};
    for (std::size_t i = 1; i < n; ++i)
      u[i].pos_m = slot_to_world(u[0], m.formations[0].slots_body_m[i - 1]);
    ms.reset(m, u, rank);
  }
  void update(double t_s, double dt_s = 0.1) { update_mission(m, lim, u, t_s, dt_s, ms, t); }
};

TEST(Mission, SlotsFollowEq7AndAssemblyIsDetected) {
  Rig r(v_mission(), 3);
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
  Rig r(m, 3);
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
  Rig r(m, 3);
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

// Emergency handling: a leader and three wingmen in a V of three, heading east (a Rig of 4),
// with one event.
Mission lose_mission(MissionEvent e) {
  Mission m;
  FormationDef v;
  v.name = "v";
  v.spacing_m = 200;
  v.angle_deg = 45;
  make_slots("v", 3, 200, 45, v.slots_body_m);
  m.formations.push_back(v);
  m.waypoints_m = {{20000, 0, 1000}};
  m.events.push_back(e);
  return m;
}

MissionEvent lose_at(double t_s, int uav, bool remove = false) {
  MissionEvent e;
  e.at_time_s = t_s;
  e.action = MissionEvent::Action::kLose;
  e.uav = uav;
  e.remove = remove;
  return e;
}

TEST(MissionLose, AWingmanLostFliesOnAndTheOthersTakeTheSmallerShapeByLeastDistance) {
  Rig r(lose_mission(lose_at(1.0, 2)), 4, {0, 1, 2, 3});
  r.update(0.0);
  EXPECT_TRUE(r.ms.assembled);
  r.u[2].yaw_rad = 0.3;  // it was turning and climbing when it lost its link
  r.u[2].pitch_rad = 0.1;
  r.update(1.0);
  EXPECT_TRUE(r.ms.lost[2]);
  EXPECT_EQ(r.ms.phase[2], Phase::kLost);
  // it flies on straight and level, at its heading and speed
  EXPECT_EQ(r.t[2].kind, Target::Kind::kVelocity);
  EXPECT_NEAR(r.t[2].vel_mps.z(), 0, 1e-12);
  EXPECT_NEAR(r.t[2].vel_mps.norm(), 160, 1e-9);
  EXPECT_NEAR(std::atan2(r.t[2].vel_mps.y(), r.t[2].vel_mps.x()), 0.3, 1e-12);
  // the V for two, and the assignment of least total squared distance (both are tried)
  std::vector<Eigen::Vector3d> v2;
  make_slots("v", 2, 200, 45, v2);
  ASSERT_EQ(r.ms.slots_body_m.size(), 2u);
  for (int k = 0; k < 2; ++k) EXPECT_LT((r.ms.slots_body_m[k] - v2[k]).norm(), 1e-12);
  const int a = r.ms.slot_of[1], b = r.ms.slot_of[3];
  ASSERT_TRUE((a == 0 && b == 1) || (a == 1 && b == 0));
  auto cost = [&](int s1, int s3) {
    return (r.u[1].pos_m - slot_to_world(r.u[0], v2[s1])).squaredNorm() +
           (r.u[3].pos_m - slot_to_world(r.u[0], v2[s3])).squaredNorm();
  };
  EXPECT_LE(cost(a, b), cost(b, a));
  EXPECT_EQ(r.ms.slot_of[2], -1);
  EXPECT_EQ(r.ms.leader, 0);
  EXPECT_EQ(r.ms.reslots, 1);
  EXPECT_FALSE(r.ms.assembled);  // the wingmen must reach their new slots
  EXPECT_EQ(r.t[1].kind, Target::Kind::kSlot);
}

TEST(MissionLose, ALostLeaderIsReplacedByTheWingmanOfHighestPriority) {
  // UAV 3 ranks above UAVs 1 and 2
  Rig r(lose_mission(lose_at(2.0, 0)), 4, {0, 2, 3, 1});
  r.update(0.0);
  r.update(2.0);
  EXPECT_EQ(r.ms.leader, 3);
  EXPECT_EQ(r.ms.phase[0], Phase::kLost);
  EXPECT_EQ(r.t[3].kind, Target::Kind::kVelocity);  // it flies the route
  EXPECT_EQ(r.t[3].pos_m, r.m.waypoints_m[0]);
  EXPECT_EQ(r.t[1].kind, Target::Kind::kSlot);
  EXPECT_EQ(r.t[2].kind, Target::Kind::kSlot);
  EXPECT_NE(r.ms.slot_of[1], r.ms.slot_of[2]);
  EXPECT_EQ(r.ms.slot_of[3], -1);
}

TEST(MissionLose, ReassemblyTimeRunsFromTheLossToTheNewSlots) {
  Rig r(lose_mission(lose_at(1.0, 1, /*remove=*/true)), 4, {0, 1, 2, 3});
  r.update(0.0);
  r.update(1.0);
  EXPECT_EQ(r.ms.phase[1], Phase::kRemoved);
  EXPECT_TRUE(r.ms.removed[1]);
  EXPECT_EQ(r.t[1].vel_mps, Eigen::Vector3d::Zero());  // it stays where it left
  EXPECT_FALSE(r.ms.reassembled_after_s);
  // the wingmen reach their new slots 3.5 s later
  r.update(4.5);
  for (int i : {2, 3}) r.u[i].pos_m = r.t[i].pos_m;
  r.update(4.5);
  EXPECT_TRUE(r.ms.assembled);
  ASSERT_TRUE(r.ms.reassembled_after_s);
  EXPECT_DOUBLE_EQ(*r.ms.reassembled_after_s, 3.5);
  EXPECT_EQ(r.ms.phase[2], Phase::kFormation);
  EXPECT_EQ(r.ms.phase[1], Phase::kRemoved);  // it stays out
}

TEST(MissionLose, ANamedShapeRebuildsForFewerWingmenACustomOneKeepsItsSlots) {
  FormationDef v;
  v.name = "line_abreast";
  v.spacing_m = 150;
  make_slots(v.name, 4, 150, 45, v.slots_body_m);
  std::vector<Eigen::Vector3d> want;
  make_slots(v.name, 2, 150, 45, want);
  const auto got = slots_for(v, 2);
  ASSERT_EQ(got.size(), 2u);
  for (int k = 0; k < 2; ++k) EXPECT_LT((got[k] - want[k]).norm(), 1e-12);
  v.name = "custom";
  EXPECT_EQ(slots_for(v, 2).size(), 4u);  // the assignment picks two of the four
}

}  // namespace
}  // namespace uavsim
