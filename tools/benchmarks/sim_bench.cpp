// tools/benchmarks/sim_bench.cpp: simulation speed, in ticks per second (Google Benchmark).
//   5 UAVs:  scenes/paper_fig7.json (assembly, formation flight, dispersal)
//   swarms:  the recipe of tools/make-swarm.py and scenes/swarm_*.json (a jittered 600 m grid,
//            random headings, 160 m/s, each UAV to its own target area over the grid's square,
//            overlapping 600 m orbits, no formation: every pair kept apart as strangers), for
//            10 .. 100 000 UAVs and 1 or 2 threads. The draws use std::mt19937_64, not Python's
//            generator, so the layouts differ from the shipped files but not their density.
// Counters: ticks_per_s, uav_ticks_per_s, and state_mb: the resident memory the simulator of
// that size added (its scene, state, Bullet world and scratch), from /proc/self/statm.
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>

#include "sim/scene.h"
#include "sim/sim.h"

#ifndef UAVSIM_SOURCE_DIR
#define UAVSIM_SOURCE_DIR "."
#endif

namespace {

using namespace uavsim;

// The scene is built here, not parsed: parsing is not what is measured (a 100 000-UAV scene
// file, about 12 MB, reads in about 1.5 s: tests/faults, Item5_Memory).
Scene swarm_scene(int n) {
  Scene s = parse_scene(
      "{\"name\": \"swarm\", \"duration_s\": 600, \"separation_watch_m\": 500,"
      " \"mission\": {\"cruise_speed_mps\": 160, \"arrival_radius_m\": 300,"
      " \"loiter_radius_m\": 600},"
      " \"uavs\": [{\"id\": \"u0\", \"position_m\": [0, 0, 1000], \"speed_mps\": 160,"
      " \"target_m\": [0, 0, 1000]}]}",
      "swarm.json");
  char name[32];
  std::snprintf(name, sizeof name, "swarm%d", n);
  s.name = name;
  std::mt19937_64 rng(12345);
  const int per_row = static_cast<int>(std::ceil(std::sqrt(n)));
  const double side = per_row * 600.0;
  std::uniform_real_distribution<double> jitter(0, 300), xy(0.0, side), z(800.0, 1200.0),
      yaw(-3.141592653589793, 3.141592653589793);
  const UavSpec proto = s.uavs[0];
  s.uavs.clear();
  s.mission.targets_m.clear();
  for (int i = 0; i < n; ++i) {
    UavSpec u = proto;
    char id[16];
    std::snprintf(id, sizeof id, "u%d", i);
    u.id = id;
    u.initial.pos_m = {(i % per_row) * 600.0 + jitter(rng), (i / per_row) * 600.0 + jitter(rng),
                       z(rng)};
    u.initial.yaw_rad = yaw(rng);
    s.uavs.push_back(u);
    const double tx = xy(rng), ty = xy(rng);
    s.mission.targets_m.emplace_back(Eigen::Vector3d(tx, ty, 1000.0));
  }
  s.priority = Priority::by_index(n);
  return s;
}

// resident memory of this process, MB
double resident_mb() {
  long pages = 0, resident = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    if (std::fscanf(f, "%ld %ld", &pages, &resident) != 2) resident = 0;
    std::fclose(f);
  }
  return static_cast<double>(resident) * static_cast<double>(::sysconf(_SC_PAGESIZE)) / 1048576.0;
}

void run_ticks(benchmark::State& state, const Scene& scene, int threads = 1) {
  const double before_mb = resident_mb();
  auto shared = std::make_shared<const Scene>(scene);
  SimOptions opts;
  opts.threads = threads;
  auto sim = std::make_unique<Simulator>(shared, opts);
  sim->step();  // the first tick sizes what grows on first use
  state.counters["state_mb"] = resident_mb() - before_mb;
  for (auto _ : state) {
    if (!sim->step()) {
      state.PauseTiming();
      sim = std::make_unique<Simulator>(shared, opts);
      state.ResumeTiming();
    }
  }
  state.counters["ticks_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["uav_ticks_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * scene.size(), benchmark::Counter::kIsRate);
}

void BM_Tick_PaperFig7_5uavs(benchmark::State& state) {
  static const Scene scene = load_scene(UAVSIM_SOURCE_DIR "/scenes/paper_fig7.json");
  run_ticks(state, scene);
}
BENCHMARK(BM_Tick_PaperFig7_5uavs)->Unit(benchmark::kMicrosecond);

void BM_Tick_Swarm(benchmark::State& state) {
  const Scene scene = swarm_scene(static_cast<int>(state.range(0)));
  run_ticks(state, scene, static_cast<int>(state.range(1)));
}
// Args: UAVs, threads
BENCHMARK(BM_Tick_Swarm)
    ->ArgsProduct({{10, 100, 1000, 10000, 100000}, {1, 2}})
    ->ArgNames({"uavs", "threads"})
    ->Unit(benchmark::kMillisecond);

// one model step: the planner runs 27 candidates x (1 + samples) of these per UAV per tick
void BM_ModelStep(benchmark::State& state) {
  const Airframe a;
  KinState s;
  s.speed_mps = 150;
  const Trend f{1, 1, -1};
  for (auto _ : state) {
    s = step(a, s, f, 0.1);
    s.pitch_rad = 0;
    benchmark::DoNotOptimize(s);
  }
}
BENCHMARK(BM_ModelStep);

}  // namespace
