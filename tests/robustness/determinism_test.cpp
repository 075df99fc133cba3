// Determinism (CONVENTIONS "Determinism"): same scene and seed give a byte-identical trajectory,
// whatever the thread count. The hash is over the state bytes of every tick (sim/run_format.h).
#include <gtest/gtest.h>

#include <thread>

#include "helpers.h"
#include "sim/run_format.h"
#include "sim/runner.h"
#include "sim/sim.h"
#include "sim/sweep.h"

namespace uavsim::test {
namespace {

const fs::path kFig7 = kSourceDir / "scenes/paper_fig7.json";

TEST(Determinism, SameSceneTwiceGivesSameHash) {
  const Scene s = load_scene(kFig7);
  const Metrics a = run_headless(s);
  const Metrics b = run_headless(s);
  ASSERT_TRUE(a.completed);
  EXPECT_EQ(a.trajectory_hash.rfind("state64:", 0), 0u) << a.trajectory_hash;
  EXPECT_EQ(a.trajectory_hash, b.trajectory_hash);
  EXPECT_EQ(a.ticks, b.ticks);
}

// also a different scene must give a different hash (the hash is not a constant)
TEST(Determinism, HashDependsOnTheTrajectory) {
  const Scene s = load_scene(kFig7);
  const Scene v = make_variant(s, 12345);
  EXPECT_NE(run_headless(s).trajectory_hash, run_headless(v).trajectory_hash);
}

// two simulators on two threads at once (separate scenes and Bullet worlds): the same bytes as
// one thread alone; catches hidden shared state in the planner or the world
TEST(Determinism, TwoThreadsGiveTheSameHashAsOne) {
  const Scene s = load_scene(kFig7);
  const Scene v = make_variant(s, 99);
  const std::string solo_s = run_headless(s).trajectory_hash;
  const std::string solo_v = run_headless(v).trajectory_hash;
  for (int round = 0; round < 3; ++round) {
    std::string h1, h2, h3;
    std::thread t1([&] { h1 = run_headless(s).trajectory_hash; });
    std::thread t2([&] { h2 = run_headless(v).trajectory_hash; });
    t1.join();
    t2.join();
    std::thread t3([&] { h3 = run_headless(s).trajectory_hash; });
    const std::string h4 = run_headless(s).trajectory_hash;
    t3.join();
    EXPECT_EQ(h1, solo_s) << "round " << round;
    EXPECT_EQ(h2, solo_v) << "round " << round;
    EXPECT_EQ(h3, solo_s) << "round " << round;
    EXPECT_EQ(h4, solo_s) << "round " << round;
  }
}

// The hash is over state bytes; trajectory.csv's numbers round-trip exactly, so the file `uavsim
// run` writes, read back, hashes to what a headless run reports (and what the CLI prints). A
// formatting change that lost a digit, or a row written from the wrong state, breaks this.
TEST(Determinism, HeadlessHashIsTheHashOfTheWrittenTrajectoryReadBack) {
  TempDir tmp;
  const CmdResult r = run_uavsim("run " + quote(kFig7) + " -q --out " + quote(tmp / "out"));
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string want = hash_text(trajectory_hash(load_run(tmp / "out")));
  EXPECT_EQ(run_headless(load_scene(kFig7)).trajectory_hash, want);
  EXPECT_NE(r.out.find(want), std::string::npos) << r.out;
  const auto metrics = nlohmann::json::parse(read_text(tmp / "out/metrics.json"));
  EXPECT_EQ(metrics.at("trajectory_hash").get<std::string>(), want);
}

}  // namespace
}  // namespace uavsim::test

namespace uavsim::test {
namespace {

// a small swarm of strangers (mutual avoidance, one level a tick: decided in parallel) and the
// formation (the paper's rule, in levels): the same bytes for 1, 2 and 8 threads
TEST(Determinism, AnyThreadCountGivesTheSameHash) {
  std::vector<Scene> scenes;
  Scene f = load_scene(kFig7);
  apply_overrides(f, SceneOverrides{.duration_s = 60.0});
  scenes.push_back(f);
  nlohmann::json sw = {{"name", "swarm"}, {"duration_s", 40}, {"mission", {{"cruise_speed_mps", 160}}}};
  sw["uavs"] = nlohmann::json::array();
  for (int i = 0; i < 300; ++i) {
    const double x = (i % 20) * 600.0 + (i * 37 % 11) * 20, y = (i / 20) * 600.0 + (i * 53 % 7) * 30;
    std::string id = "u";
    id += std::to_string(i);
    sw["uavs"].push_back({{"id", id},
                          {"position_m", {x, y, 1000 + (i % 5) * 20}},
                          {"yaw_deg", (i * 97) % 360 - 180},
                          {"target_m", {12000 - x, 9000 - y, 1000}}});
  }
  scenes.push_back(scene_from_json(sw));
  for (const Scene& s : scenes) {
    std::string first, first_metrics;
    for (int threads : {1, 2, 8}) {
      RunOptions o;
      o.threads = threads;
      Metrics m = run_headless(s, o);
      ASSERT_TRUE(m.completed) << s.name;
      // and every figure of metrics.json (each UAV's is taken on the thread that owns the UAV,
      // the sums over UAVs in index order), all but the wall clock
      m.wall_time_s = 0;
      const std::string metrics = m.to_json_text(s);
      if (first.empty()) {
        first = m.trajectory_hash;
        first_metrics = metrics;
      } else {
        EXPECT_EQ(m.trajectory_hash, first) << s.name << ", threads: " << threads;
        EXPECT_EQ(metrics, first_metrics) << s.name << ", threads: " << threads;
      }
    }
  }
}

}  // namespace
}  // namespace uavsim::test
