// Scene regression: every shipped scene meets its own expect block, and the paper's two
// comparisons hold (Figure 4: priority versus mutual avoidance; Figure 5: the models).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>

#include "sim/expect.h"
#include "sim/recorder.h"
#include "sim/run_format.h"
#include "sim/runner.h"
#include "sim/sim.h"
#include "test_util.h"
#include "tests/shipped_scenes.h"

namespace uavsim {
namespace {

std::vector<std::string> shipped_scenes() {
  std::vector<std::string> out;
  for (const auto& p : test::shipped_scene_files()) out.push_back(p.filename().string());
  return out;
}

class ShippedScene : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScene, MeetsItsExpectations) {
  const Scene s = load_scene(test::source_dir() + "/scenes/" + GetParam());
  ASSERT_FALSE(s.expect.empty()) << GetParam() << " has no expect block";
  // the paper's rule (for the formation, or for every pair), never a comparison mode
  ASSERT_TRUE(s.avoidance == Avoidance::kPriority || s.avoidance == Avoidance::kPriorityAll);
  const Metrics m = run_headless(s);
  // every shipped scene: no collisions of any kind, no limit broken
  EXPECT_EQ(m.collisions, 0);
  EXPECT_EQ(m.terrain_collisions, 0);
  EXPECT_EQ(m.obstacle_collisions, 0);
  EXPECT_EQ(m.constraint_violations, 0);
  EXPECT_EQ(m.numerical_faults, 0);
  for (const auto& r : check_expectations(s, m))
    EXPECT_TRUE(r.pass) << GetParam() << ": " << r.figure << " measured " << r.measured
                        << ", expected " << r.expected << " " << r.where;
}

INSTANTIATE_TEST_SUITE_P(Scenes, ShippedScene, ::testing::ValuesIn(shipped_scenes()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string n = p.param.substr(0, p.param.size() - 5);
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

// metrics.json agrees with a recomputation from trajectory.csv over the whole Fig. 7 mission
// (assembly, formation, dispersal, orbits): the figures the README quotes are the rows' figures
TEST(PaperFig7, MetricsAgreeWithARecomputationFromTheTrajectory) {
  const Scene s = load_scene(test::source_dir() + "/scenes/paper_fig7.json");
  const test::TempDir dir;
  const Metrics m = run_to_dir(s, dir / "run").metrics;
  const RunData run = load_run(dir / "run");
  ASSERT_EQ(run.tick_count(), 2001u);
  // formation error: wingmen in the formation phase, against their slot (the row's target)
  double sq = 0;
  std::int64_t samples = 0;
  for (std::size_t k = 0; k < run.tick_count(); ++k)
    for (std::size_t i = 1; i < run.uav_count(); ++i)
      if (run.at(k, i).phase == Phase::kFormation) {
        sq += (run.at(k, i).pos_m - run.at(k, i).target_m).squaredNorm();
        ++samples;
      }
  ASSERT_GT(samples, 0);
  EXPECT_EQ(samples, m.formation_error_samples);
  EXPECT_NEAR(std::sqrt(sq / static_cast<double>(samples)), m.formation_error_rms_m(), 1e-9);
  // assembly: the first row in which every UAV is in the formation phase
  std::optional<double> assembled;
  for (std::size_t k = 0; k < run.tick_count() && !assembled; ++k) {
    bool all = true;
    for (std::size_t i = 0; i < run.uav_count(); ++i) all = all && run.at(k, i).phase == Phase::kFormation;
    if (all) assembled = run.t_s[k];
  }
  ASSERT_TRUE(assembled && m.assembly_time_s);
  EXPECT_EQ(*assembled, *m.assembly_time_s);
  for (std::size_t i = 0; i < run.uav_count(); ++i) {
    // trend reversals (+1 <-> -1 on consecutive rows) and the first orbit row
    std::int64_t pitch = 0, yaw = 0;
    std::optional<double> arrival;
    for (std::size_t k = 0; k < run.tick_count(); ++k) {
      const TrajectorySample& r = run.at(k, i);
      if (k > 0) {
        pitch += r.f.f_pitch * run.at(k - 1, i).f.f_pitch < 0;
        yaw += r.f.f_yaw * run.at(k - 1, i).f.f_yaw < 0;
      }
      if (!arrival && r.phase == Phase::kLoiter) arrival = run.t_s[k];
    }
    EXPECT_EQ(pitch, m.per_uav[i].pitch_reversals) << run.uavs[i].id;
    EXPECT_EQ(yaw, m.per_uav[i].yaw_reversals) << run.uavs[i].id;
    ASSERT_TRUE(arrival && m.per_uav[i].arrival_time_s) << run.uavs[i].id;
    EXPECT_EQ(*arrival, *m.per_uav[i].arrival_time_s);
  }
  // separation: the continuous-time minimum can only be below the sampled one, by less than
  // what two UAVs close in half a tick (600 m/s at most)
  double sampled = 1e300;
  for (std::size_t k = 0; k < run.tick_count(); ++k)
    for (std::size_t i = 0; i < run.uav_count(); ++i)
      for (std::size_t j = i + 1; j < run.uav_count(); ++j)
        sampled = std::min(sampled, (run.at(k, i).pos_m - run.at(k, j).pos_m).norm());
  EXPECT_LE(m.min_separation_m, sampled);
  EXPECT_GE(m.min_separation_m, sampled - 600 * 0.05);
}

// time for each wingman to first come within the assembly tolerance of its slot
std::vector<double> slot_times(Scene s, Avoidance a) {
  s.avoidance = a;
  std::vector<double> first(s.size(), -1);
  Simulator sim(s);
  do {
    const auto& st = sim.state();
    for (std::size_t i = 1; i < s.size(); ++i)
      if (first[i] < 0 &&
          (st.uav[i].pos_m - st.target[i].pos_m).norm() <= s.mission.assembly_tolerance_m &&
          st.tick > 0)
        first[i] = st.t_s;
  } while (sim.step());
  return first;
}

TEST(PaperFig4, PriorityAvoidanceSwapsSoonerThanMutual) {
  const Scene s = load_scene(test::source_dir() + "/scenes/paper_fig4_swap.json");
  const auto pr = slot_times(s, Avoidance::kPriority);
  const auto mu = slot_times(s, Avoidance::kMutual);
  ASSERT_GT(pr[1], 0);
  ASSERT_GT(pr[2], 0);
  // under the paper's rule both wingmen are in their slots; under mutual avoidance the mirrored
  // pair keeps dodging each other: at least twice as late, or never (section 4.2)
  const double pr_last = std::max(pr[1], pr[2]);
  const double mu_last = (mu[1] < 0 || mu[2] < 0) ? 1e9 : std::max(mu[1], mu[2]);
  EXPECT_GE(mu_last, 2 * pr_last);
  // and the senior wingman flies straight through: it does not wait for the junior
  EXPECT_LT(pr[1], pr[2]);
}

// The scene is an exact mirror image about the leader's track (y -> -y swaps the wingmen), and
// mutual avoidance plans simultaneously with mirror-consistent ties: the run stays exactly
// symmetric, so neither wingman can pass the other. They never collide, never cross the track
// to their slots, and never stop trying (they keep manoeuvring against each other's barrier):
// the stand-off the paper describes ("they repeatedly avoid each other ... difficulties reaching
// the target points").
TEST(PaperFig4, MutualAvoidanceStaysMirrorSymmetricAndStandsOff) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig4_swap.json");
  s.avoidance = Avoidance::kMutual;
  MemoryRecorder mem(s);
  Simulator sim(s, &mem);
  const Metrics m = sim.run();
  EXPECT_EQ(m.collisions, 0);
  EXPECT_GE(m.min_separation_m, 100);
  EXPECT_FALSE(m.assembly_time_s.has_value());
  const RunData& run = mem.run();
  std::size_t active = 0, late = 0;
  for (std::size_t k = 0; k < run.tick_count(); ++k) {
    const auto& w1 = run.at(k, 1);
    const auto& w2 = run.at(k, 2);
    ASSERT_EQ(w1.pos_m.y(), -w2.pos_m.y()) << "tick " << k;
    ASSERT_EQ(w1.pos_m.x(), w2.pos_m.x()) << "tick " << k;
    ASSERT_EQ(w1.pos_m.z(), w2.pos_m.z()) << "tick " << k;
    ASSERT_GT(w1.pos_m.y(), 0) << "wing1 never crosses to its slot's side, tick " << k;
    if (run.t_s[k] > 20) {
      ++late;
      active += !(w1.f == Trend{});
    }
  }
  EXPECT_GT(active, late / 2) << "the wingmen keep manoeuvring against each other";
}

}  // namespace
}  // namespace uavsim
