// tools/bench/sim_bench.cpp: simulation speed, in ticks per second (Google Benchmark).
//   5 UAVs:    scenes/paper_fig7.json (assembly, formation flight, dispersal)
//   100, 1000: a swarm scattered over a square, each flying across it to its own target area,
//              with priority avoidance among all of them (one UAV per ~0.36 km^2, 800-1200 m up)
#include <benchmark/benchmark.h>

#include <cmath>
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

Scene swarm_scene(int n) {
  std::mt19937_64 rng(12345);
  const double side = std::sqrt(static_cast<double>(n)) * 600.0;
  std::uniform_real_distribution<double> xy(0.0, side), z(800.0, 1200.0), yaw(-180.0, 180.0);
  std::ostringstream os;
  os.precision(17);
  os << "{\"name\": \"swarm" << n
     << "\", \"duration_s\": 600, \"mission\": {\"cruise_speed_mps\": 160},"
     << " \"uavs\": [";
  for (int i = 0; i < n; ++i) {
    // starts on a jittered grid so no two spheres overlap
    const int per_row = static_cast<int>(std::ceil(std::sqrt(n)));
    const double x = (i % per_row) * 600.0 + std::uniform_real_distribution<double>(0, 300)(rng);
    const double y = (i / per_row) * 600.0 + std::uniform_real_distribution<double>(0, 300)(rng);
    os << (i ? "," : "") << "{\"id\": \"u" << i << "\", \"position_m\": [" << x << ", " << y << ", "
       << z(rng) << "], \"yaw_deg\": " << yaw(rng) << ", \"target_m\": [" << xy(rng) << ", "
       << xy(rng) << ", 1000]}";
  }
  os << "]}";
  return parse_scene(os.str(), "swarm.json");
}

void run_ticks(benchmark::State& state, const Scene& scene, int threads = 1) {
  auto shared = std::make_shared<const Scene>(scene);
  SimOptions opts;
  opts.threads = threads;
  auto sim = std::make_unique<Simulator>(shared, opts);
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
BENCHMARK(BM_Tick_Swarm)->ArgsProduct({{100, 1000}, {1, 2}})->Unit(benchmark::kMillisecond);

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
