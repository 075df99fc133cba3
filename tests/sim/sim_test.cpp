// The tick loop: continuous-time separation, outputs, determinism, limits accounting.
#include "sim/runner.h"
#include "sim/sim.h"

#include <gtest/gtest.h>

#include <charconv>
#include <fstream>
#include <sstream>

#include "sim/recorder.h"
#include "test_util.h"

namespace uavsim {
namespace {

// two UAVs flying head-on at 300 m/s each, offset sideways by `miss_m`, avoidance off
std::string head_on(double miss_m, double dt) {
  std::ostringstream os;
  os << R"({"dt_s": )" << dt << R"(, "duration_s": 20, "avoidance": "none",
    "airframe": {"speed_init_mps": 300},
    "mission": {"cruise_speed_mps": 300, "loiter_radius_m": 1500, "arrival_radius_m": 100},
    "uavs": [
      {"id": "a", "position_m": [-3015, 0, 1000], "yaw_deg": 0, "target_m": [30000, 0, 1000]},
      {"id": "b", "position_m": [3015, )"
     << miss_m << R"(, 1000], "yaw_deg": 180, "target_m": [-30000, )" << miss_m << R"(, 1000]}]})";
  return os.str();
}

TEST(Sim, AHeadOnPassBetweenTwoSamplesIsACollision) {
  // at 600 m/s closing and dt 0.5 s the two are 150 m apart at one sample and past each other
  // at the next: only the continuous check sees the 60 m pass
  for (double dt : {0.1, 0.5}) {
    const Metrics m = run_headless(test::scene_from(head_on(60, dt)));
    EXPECT_EQ(m.collisions, 1) << "dt " << dt;
    EXPECT_NEAR(m.min_separation_m, 60, 0.5) << "dt " << dt;
    EXPECT_NEAR(m.min_separation_time_s, 10.05, 0.06) << "dt " << dt;
  }
  // 101 m apart: close, but no collision
  const Metrics m = run_headless(test::scene_from(head_on(101, 0.5)));
  EXPECT_EQ(m.collisions, 0);
  EXPECT_NEAR(m.min_separation_m, 101, 0.5);
}

TEST(Sim, SameSceneSameBytes) {
  const Scene s = load_scene(test::source_dir() + "/scenes/paper_fig7.json");
  const Metrics a = run_headless(s), b = run_headless(s);
  EXPECT_EQ(a.trajectory_hash, b.trajectory_hash);
  EXPECT_EQ(a.ticks, 2000);
  EXPECT_EQ(a.min_separation_m, b.min_separation_m);
}

TEST(Sim, OutputFilesHeaderRowsAndExactNumbers) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig7.json");
  apply_overrides(s, SceneOverrides{.duration_s = 5.0});
  const auto dir = test::temp_dir("out");
  Metrics m;
  {
    RunRecorder rec(dir / "run");
    Simulator sim(s, &rec);
    m = sim.run();
    rec.commit(s, m);
  }
  for (const char* f : {"trajectory.csv", "metrics.json", "events.jsonl", "run_scene.json"})
    EXPECT_TRUE(std::filesystem::exists(dir / "run" / f)) << f;
  std::ifstream in(dir / "run" / "trajectory.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line + "\n", trajectory_csv_header());
  int rows = 0;
  std::string first_data;
  while (std::getline(in, line)) {
    if (rows == 0) first_data = line;
    ++rows;
  }
  EXPECT_EQ(rows, 5 * 51);  // 5 UAVs x (50 ticks + the final state)
  // the first row is the leader's start, written so it reads back exactly
  EXPECT_EQ(first_data.substr(0, first_data.find(",assemble")).substr(0, 8), "0,0,0,0,");
  std::ifstream mj(dir / "run" / "metrics.json");
  std::stringstream ss;
  ss << mj.rdbuf();
  const auto j = nlohmann::json::parse(ss.str());
  for (const char* key :
       {"uavs", "ticks", "dt_s", "sim_time_s", "wall_time_s", "min_separation_m",
        "min_separation_pair", "min_separation_time_s", "collisions", "terrain_collisions",
        "obstacle_collisions", "min_terrain_clearance_m", "constraint_violations",
        "assembly_time_s", "formation_error_rms_m", "formation_error_max_m", "per_uav"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["ticks"], 50);
  EXPECT_EQ(j["per_uav"].size(), 5u);
  EXPECT_EQ(j["trajectory_hash"], m.trajectory_hash);
  for (const char* key :
       {"id", "path_length_m", "arrival_time_s", "max_yaw_rate_rps", "max_pitch_rate_rps"})
    EXPECT_TRUE(j["per_uav"][0].contains(key)) << key;
  // the written file hashes to what the headless run reports
  EXPECT_EQ(run_headless(s).trajectory_hash, m.trajectory_hash);
}

TEST(Sim, RowsPairEachStateWithTheCommandAppliedOverTheNextTick) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig5_a.json");
  apply_overrides(s, SceneOverrides{.duration_s = 3.0});
  Simulator sim(s);
  std::vector<KinState> before;
  std::vector<Command> cmd;
  while (true) {
    before = sim.state().uav;
    const bool more = sim.step();
    cmd = sim.state().cmd;
    if (!more) break;
    // after step(): state is t + dt; the command recorded at t must reproduce it
    for (std::size_t i = 0; i < s.size(); ++i) {
      const KinState expect = step(s.uavs[i].airframe, before[i], cmd[i].f, s.dt_s);
      ASSERT_EQ(expect.pos_m, sim.state().uav[i].pos_m);
    }
  }
}

TEST(Sim, PointMassModelBreaksTheRateLimitsAndTheyAreCounted) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig5_a.json");
  const Metrics paper = run_headless(s);
  apply_overrides(s, SceneOverrides{.model = "pointmass"});
  const Metrics pm = run_headless(s);
  EXPECT_EQ(paper.constraint_violations, 0);
  EXPECT_GT(pm.constraint_violations, 0);
  double max_rate = 0;
  for (const auto& u : pm.per_uav) max_rate = std::max(max_rate, u.max_yaw_rate_rps);
  EXPECT_GT(max_rate, s.uavs[0].airframe.yaw_rate_max_rps * 10);
  for (const auto& u : paper.per_uav)
    EXPECT_LE(u.max_yaw_rate_rps, s.uavs[0].airframe.yaw_rate_max_rps + 1e-12);
}

TEST(Sim, InterruptedRunKeepsWhatItComputed) {
  const Scene s = load_scene(test::source_dir() + "/scenes/paper_fig7.json");
  std::atomic<bool> stop{true};
  const Metrics m = run_headless(s, &stop);
  EXPECT_FALSE(m.completed);
  EXPECT_EQ(m.stop_reason, "interrupted");
  EXPECT_EQ(m.ticks, 1);
}

TEST(Sim, TickTimesAreExactDecimals) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig7.json");
  apply_overrides(s, SceneOverrides{.duration_s = 50.0});
  Simulator sim(s);
  while (sim.step()) {
  }
  EXPECT_EQ(sim.state().t_s, 50.0);
  char buf[32];
  const auto r = std::to_chars(buf, buf + 32, 493 / 10.0);
  EXPECT_EQ(std::string(buf, r.ptr), "49.3");
}

}  // namespace
}  // namespace uavsim

namespace uavsim {
namespace {

// a run recorded in memory is exactly what its directory reads back as
TEST(Sim, MemoryRecorderHoldsWhatTheRunDirectoryReadsBackAs) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig4_swap.json");
  apply_overrides(s, SceneOverrides{.duration_s = 8.0, .avoidance = "none"});
  const auto dir = test::temp_dir("memrec");
  MemoryRecorder mem(s);
  RunOptions o;
  o.observers = {&mem};
  const RunDirResult r = run_to_dir(s, dir / "run", o);
  const RunData disk = load_run(dir / "run");
  const RunData& ram = mem.run();
  ASSERT_EQ(ram.tick_count(), disk.tick_count());
  ASSERT_EQ(ram.samples.size(), disk.samples.size());
  for (std::size_t k = 0; k < ram.samples.size(); ++k) {
    ASSERT_EQ(ram.samples[k].pos_m, disk.samples[k].pos_m) << k;
    ASSERT_EQ(ram.samples[k].f, disk.samples[k].f) << k;
    ASSERT_EQ(ram.samples[k].phase, disk.samples[k].phase) << k;
  }
  EXPECT_EQ(ram.events.size(), disk.events.size());
  EXPECT_EQ(ram.uavs.size(), disk.uavs.size());
  EXPECT_EQ(ram.uavs[2].id, "wing2");
  EXPECT_EQ(hash_text(trajectory_hash(ram)), r.metrics.trajectory_hash);
  // avoidance off: the swap collides, and the episode is indexed from the events in memory too
  ASSERT_FALSE(disk.collisions.empty());
  EXPECT_EQ(ram.collisions.size(), disk.collisions.size());
}

}  // namespace
}  // namespace uavsim
