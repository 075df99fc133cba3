// The tick loop: continuous-time separation, outputs, determinism, limits accounting.
#include "sim/runner.h"
#include "sim/sim.h"

#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <set>
#include <sstream>

#include "sim/recorder.h"
#include "sim/run_format.h"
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

// trajectory.csv holds exactly the simulated states (read back, they are the scene's starts and
// hash to the run's hash), and metrics.json agrees with a recomputation from the rows
TEST(Sim, OutputsReadBackExactlyAndMetricsAgreeWithTheRows) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig7.json");
  apply_overrides(s, SceneOverrides{.duration_s = 5.0});
  const test::TempDir dir;
  const Metrics m = run_to_dir(s, dir / "run").metrics;
  const RunData run = load_run(dir / "run");
  ASSERT_EQ(run.tick_count(), 51u);  // 50 ticks + the final state
  ASSERT_EQ(run.uav_count(), 5u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    EXPECT_EQ(run.uavs[i].id, s.uavs[i].id);
    EXPECT_EQ(run.at(0, i).pos_m, s.uavs[i].initial.pos_m) << "exact, not rounded";
    EXPECT_EQ(run.at(0, i).yaw_rad, s.uavs[i].initial.yaw_rad);
  }
  EXPECT_EQ(hash_text(trajectory_hash(run)), m.trajectory_hash);
  const auto j = nlohmann::json::parse(std::ifstream(dir / "run" / "metrics.json"));
  EXPECT_EQ(j["ticks"], 50);
  EXPECT_EQ(j["trajectory_hash"], m.trajectory_hash);
  ASSERT_EQ(j["per_uav"].size(), 5u);
  for (std::size_t i = 0; i < s.size(); ++i) {
    double vmin = 1e300, vmax = 0, yaw_rate = 0;
    for (std::size_t k = 0; k < run.tick_count(); ++k) {
      vmin = std::min(vmin, run.at(k, i).speed_mps);
      vmax = std::max(vmax, run.at(k, i).speed_mps);
      yaw_rate = std::max(yaw_rate, std::abs(run.at(k, i).yaw_rate_rps));
    }
    const auto& u = j["per_uav"][i];
    EXPECT_EQ(u["id"], s.uavs[i].id);
    EXPECT_EQ(u["min_speed_mps"].get<double>(), vmin) << i;
    EXPECT_EQ(u["max_speed_mps"].get<double>(), vmax) << i;
    EXPECT_EQ(u["max_yaw_rate_rps"].get<double>(), yaw_rate) << i;
  }
}

// ids with commas, quotes and newlines are quoted per RFC 4180 and read back as written
TEST(Sim, AwkwardIdsAreQuotedAndReadBack) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig4_swap.json");
  apply_overrides(s, SceneOverrides{.duration_s = 1.0});
  s.uavs[1].id = "wing,1";
  s.uavs[2].id = "say \"two\"\nplease";
  const test::TempDir dir;
  const Metrics m = run_to_dir(s, dir / "run").metrics;
  std::ifstream in(dir / "run" / "trajectory.csv");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(",\"wing,1\","), std::string::npos);
  EXPECT_NE(ss.str().find(",\"say \"\"two\"\"\nplease\","), std::string::npos);
  const RunData run = load_run(dir / "run");
  EXPECT_EQ(run.uavs[2].id, s.uavs[2].id);
  EXPECT_EQ(run.tick_count(), 11u);
  EXPECT_EQ(hash_text(trajectory_hash(run)), m.trajectory_hash);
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
    // after step(): state is t + dt; the command recorded at t must reproduce it (the tick loop
    // integrates eq. 6 with the tabulated closed form: the model's step to rounding)
    for (std::size_t i = 0; i < s.size(); ++i) {
      const KinState expect = step(s.uavs[i].airframe, before[i], cmd[i].f, s.dt_s);
      ASSERT_LT((expect.pos_m - sim.state().uav[i].pos_m).norm(), 1e-9);
      ASSERT_NEAR(expect.speed_mps, sim.state().uav[i].speed_mps, 1e-12);
      ASSERT_NEAR(wrap_angle(expect.yaw_rad - sim.state().uav[i].yaw_rad), 0, 1e-12);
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

// t = tick * dt without drift: every recorded time is the double nearest its decimal value
// (0.1 * 493 would be 49.300000000000004), so the CSV says 49.3
TEST(Sim, TickTimesAreExactDecimals) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig7.json");
  apply_overrides(s, SceneOverrides{.duration_s = 50.0});
  MemoryRecorder mem(s);
  Simulator sim(s, &mem);
  while (sim.step()) {
  }
  const RunData& run = mem.run();
  ASSERT_EQ(run.tick_count(), 501u);
  for (std::size_t k = 0; k < run.tick_count(); ++k)
    ASSERT_EQ(run.t_s[k], static_cast<double>(k) / 10.0) << "tick " << k;
  EXPECT_EQ(run.t_s[493], 49.3);
  EXPECT_EQ(sim.state().t_s, 50.0);
}

}  // namespace
}  // namespace uavsim

namespace uavsim {
namespace {

// a run recorded in memory is exactly what its directory reads back as
TEST(Sim, MemoryRecorderHoldsWhatTheRunDirectoryReadsBackAs) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig4_swap.json");
  apply_overrides(s, SceneOverrides{.duration_s = 8.0, .avoidance = "none"});
  const test::TempDir dir;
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

namespace uavsim {
namespace {

// trajectory.h5 holds exactly trajectory.csv's values; --record-every keeps every k-th tick and
// the last; no trajectory at all still gives the same hash (it is over the state, every tick)
TEST(Sim, Hdf5RecordEveryAndNoTrajectoryAgreeWithTheCsv) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig7.json");
  apply_overrides(s, SceneOverrides{.duration_s = 10.0});
  const test::TempDir dir;
  const Metrics csv_m = run_to_dir(s, dir / "csv").metrics;
  RunWriter::Options h5;
  h5.trajectory = TrajectoryFormat::kHdf5;
  const Metrics h5_m = run_to_dir(s, dir / "h5", {}, h5).metrics;
  EXPECT_EQ(h5_m.trajectory_hash, csv_m.trajectory_hash);
  EXPECT_FALSE(std::filesystem::exists(dir / "h5" / "trajectory.csv"));
  ASSERT_TRUE(std::filesystem::exists(dir / "h5" / "trajectory.h5"));
  const RunData a = load_run(dir / "csv"), b = load_run(dir / "h5");
  ASSERT_EQ(a.samples.size(), b.samples.size());
  EXPECT_EQ(a.t_s, b.t_s);
  for (std::size_t k = 0; k < a.samples.size(); ++k) {
    ASSERT_EQ(a.samples[k].pos_m, b.samples[k].pos_m) << k;
    ASSERT_EQ(a.samples[k].yaw_rate_rps, b.samples[k].yaw_rate_rps) << k;
    ASSERT_EQ(a.samples[k].f, b.samples[k].f) << k;
    ASSERT_EQ(a.samples[k].target_m, b.samples[k].target_m) << k;
    ASSERT_EQ(a.samples[k].phase, b.samples[k].phase) << k;
  }
  EXPECT_EQ(hash_text(trajectory_hash(b)), csv_m.trajectory_hash);

  RunWriter::Options every7;
  every7.record_every = 7;
  const Metrics e_m = run_to_dir(s, dir / "every7", {}, every7).metrics;
  EXPECT_EQ(e_m.trajectory_hash, csv_m.trajectory_hash);
  const RunData e = load_run(dir / "every7");
  ASSERT_EQ(e.tick_count(), 100u / 7 + 1 + 1);  // ticks 0, 7, ..., 98, and the last (100)
  EXPECT_EQ(e.t_s[1], 0.7);
  EXPECT_EQ(e.t_s.back(), 10.0);
  EXPECT_EQ(e.samples.back().pos_m, a.samples.back().pos_m);

  RunWriter::Options none;
  none.trajectory = TrajectoryFormat::kNone;
  EXPECT_EQ(run_to_dir(s, dir / "none", {}, none).metrics.trajectory_hash, csv_m.trajectory_hash);
  EXPECT_FALSE(std::filesystem::exists(dir / "none" / "trajectory.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "none" / "metrics.json"));
  // an HDF5 run into the CSV run's directory replaces the whole set: no stale trajectory.csv
  run_to_dir(s, dir / "csv", {}, h5);
  EXPECT_FALSE(std::filesystem::exists(dir / "csv" / "trajectory.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "csv" / "trajectory.h5"));
}

}  // namespace
}  // namespace uavsim

namespace uavsim {
namespace {

// the per-UAV arrays of run_scene.json and metrics.json are printed one element at a time;
// the bytes must be the tree's own dump(2), whatever sits around the array
TEST(JsonText, DumpWithArrayIsTheTreesDump) {
  using nlohmann::json;
  auto element = [](std::size_t i) {
    return json{{"id", "u\"" + std::to_string(i) + "\n"},
                {"nested", {{"a", json::array({1.5, nullptr, "x"})}, {"b", json::object()}}},
                {"empty", json::array()},
                {"value", 0.1 * static_cast<double>(i)}};
  };
  // the array's key first, in the middle and last in key order; empty, one and several elements
  for (const char* key : {"aaa", "mmm", "zzz"}) {
    for (std::size_t n : {0u, 1u, 3u}) {
      json top = {{"b", 1}, {"c", {{"nested", {{"aaa", 2}}}}}, {"y", "text with\nlines"}};
      top[key] = nullptr;
      json whole = top;
      json arr = json::array();
      for (std::size_t i = 0; i < n; ++i) arr.push_back(element(i));
      whole[key] = arr;
      EXPECT_EQ(dump_with_array(top, key, n, [&](std::size_t i, json& e) { e = element(i); }),
                whole.dump(2))
          << key << " " << n;
    }
  }
}

TEST(JsonText, RunSceneAndMetricsTextsAreTheTreesDumps) {
  for (const char* name : {"paper_fig7.json", "ridge_crossing.json", "swarm_100.json"}) {
    Scene s = load_scene(test::source_dir() + "/scenes/" + name);
    apply_overrides(s, SceneOverrides{.duration_s = 2.0});
    const Metrics m = run_headless(s);
    EXPECT_EQ(run_scene_json_text(s), run_scene_json(s).dump(2) + "\n") << name;
    EXPECT_EQ(m.to_json_text(s), m.to_json(s).dump(2) + "\n") << name;
    EXPECT_GT(m.to_json(s).at("per_uav").size(), 1u) << name;
  }
}

// The stage timer (SimOptions::time_stages) times every stage each time it runs, sums to no
// more than the run's wall clock, and changes nothing: the same trajectory hash as without it.
TEST(StageTimer, TimesEveryStageAndChangesNoResult) {
  Scene s = load_scene(test::source_dir() + "/scenes/paper_fig7.json");
  s.duration_s = 20;
  auto shared = std::make_shared<const Scene>(s);
  SimOptions timed;
  timed.time_stages = true;
  timed.threads = 2;
  Simulator a(shared, timed);
  const auto t0 = std::chrono::steady_clock::now();
  const Metrics& ma = a.run();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  SimOptions plain;
  plain.threads = 1;
  Simulator b(shared, plain);
  const Metrics& mb = b.run();
  EXPECT_EQ(ma.trajectory_hash, mb.trajectory_hash);
  ASSERT_TRUE(ma.completed);

  const StageTimer& t = a.state().timer;
  ASSERT_TRUE(t.on);
  double sum = 0;
  for (std::size_t k = 0; k < kStageCount; ++k) {
    const Stage st = static_cast<Stage>(k);
    // the last tick stops after record: the stages before it run once more than those after
    const bool before_integrate = st < Stage::kIntegrate;
    EXPECT_EQ(t.runs_of(st), ma.ticks + (before_integrate ? 1 : 0)) << stage_name(st);
    EXPECT_GE(t.seconds_of(st), 0.0) << stage_name(st);
    sum += t.seconds_of(st);
  }
  EXPECT_GT(t.seconds_of(Stage::kPlanDecide), 0.0);
  EXPECT_LE(sum, wall);
  // every stage has its own name
  std::set<std::string> names;
  for (std::size_t k = 0; k < kStageCount; ++k) names.insert(stage_name(static_cast<Stage>(k)));
  EXPECT_EQ(names.size(), kStageCount);
  EXPECT_EQ(names.count("?"), 0u);

  // off by default: nothing timed
  const StageTimer& off = b.state().timer;
  EXPECT_FALSE(off.on);
  for (std::size_t k = 0; k < kStageCount; ++k) {
    EXPECT_EQ(off.runs[k], 0);
    EXPECT_EQ(off.seconds[k], 0.0);
  }
}

}  // namespace
}  // namespace uavsim
