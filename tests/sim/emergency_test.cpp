// Emergency handling in the full tick loop: a UAV lost mid-flight (planner/mission.h).
#include <gtest/gtest.h>

#include "sim/runner.h"
#include "sim/scene.h"
#include "sim/sim.h"
#include "test_util.h"

namespace uavsim {
namespace {

Scene fig7_losing(const char* id, bool remove) {
  Scene s = load_scene(std::filesystem::path(test::source_dir()) / "scenes" / "paper_fig7.json");
  MissionEvent e;
  e.at_time_s = 80.0;
  e.action = MissionEvent::Action::kLose;
  for (std::size_t i = 0; i < s.size(); ++i)
    if (s.uavs[i].id == id) e.uav = static_cast<int>(i);
  e.remove = remove;
  s.mission.events.insert(s.mission.events.begin(), e);
  return s;
}

TEST(Emergency, ARemovedWingmanLeavesTheWorldAndTheRestReassemble) {
  const Scene s = fig7_losing("wing2", /*remove=*/true);
  Simulator sim(s);
  Eigen::Vector3d left_at = Eigen::Vector3d::Zero();
  double closest_after = 1e18;
  bool seen = false;
  do {
    const SimState& st = sim.state();
    if (st.mission.removed[2]) {
      if (!seen) left_at = st.uav[2].pos_m;
      seen = true;
      EXPECT_EQ(st.uav[2].pos_m, left_at) << "t " << st.t_s;  // it does not move
      EXPECT_EQ(st.mission.phase[2], Phase::kRemoved);
      for (std::size_t j = 0; j < st.uav.size(); ++j)
        if (j != 2) closest_after = std::min(closest_after, (st.uav[j].pos_m - left_at).norm());
    }
  } while (sim.step());
  ASSERT_TRUE(seen);
  const Metrics& m = sim.state().metrics;
  EXPECT_EQ(m.collisions, 0);
  ASSERT_TRUE(m.reassembly_time_s.has_value());
  EXPECT_LE(*m.reassembly_time_s, 40.0);
  EXPECT_TRUE(m.all_arrived());  // the four that are left
  EXPECT_FALSE(m.per_uav[2].arrival_time_s);
  // nothing measures against a UAV that is gone: its own closest approach stops at removal,
  // though the others fly past where it left (it is no obstacle to them either)
  EXPECT_GT(m.per_uav[2].min_separation_m, 0.0);
  EXPECT_LT(closest_after, 1e18);
}

TEST(Emergency, ALostLeaderFliesOnStraightAndLevelAndWing1TakesTheRoute) {
  const Scene s = fig7_losing("lead", /*remove=*/false);
  Simulator sim(s);
  double z_at_loss = 0;
  bool lost = false;
  do {
    const SimState& st = sim.state();
    if (st.mission.lost[0]) {
      if (!lost) z_at_loss = st.uav[0].pos_m.z();
      lost = true;
      EXPECT_EQ(st.mission.leader, 1);
      if (!st.mission.dispersed) {
        EXPECT_EQ(st.target[1].kind, Target::Kind::kVelocity);
      }
    }
  } while (sim.step());
  ASSERT_TRUE(lost);
  const SimState& st = sim.state();
  // 120 s after the loss the old leader is still at its altitude, flying level
  EXPECT_NEAR(st.uav[0].pos_m.z(), z_at_loss, 50.0);
  EXPECT_NEAR(st.uav[0].pitch_rad, 0.0, 0.05);
  EXPECT_EQ(st.metrics.collisions, 0);
  EXPECT_GE(st.metrics.min_separation_m, 100.0);
}

}  // namespace
}  // namespace uavsim
