// tools/benchmarks/sim_bench.cpp: simulation speed, in ticks per second (Google Benchmark).
//   5 UAVs:  scenes/paper_fig7.json (assembly, formation flight, dispersal), whole missions
//   swarms:  the recipe of tools/make-swarm.py and scenes/swarm_*.json (a jittered 600 m grid,
//            random headings redrawn where a pair would touch within 2 s flying straight on,
//            160 m/s, each UAV to its own target area over the grid's square, overlapping 600 m
//            orbits, no formation: every pair kept apart as strangers), for 10 .. 100 000 UAVs
//            and 1 or 2 threads. The draws use std::mt19937_64, not Python's generator, so the
//            layouts differ from the shipped files but not their density.
// A swarm is timed over a fixed window: ticks 1 .. kWindow of its flight (tick 0 sizes what grows
// on first use), repeated from a fresh simulator until the run is long enough. Every size and
// thread count so does the same simulated work, and a before/after comparison compares like
// with like (an open-ended run would time later, denser ticks the faster the code is).
// Counters: ticks_per_s, uav_ticks_per_s, and state_mb: the resident memory the simulator of
// that size added (its scene, state, Bullet world and scratch), from /proc/self/statm.
#include <benchmark/benchmark.h>
#include <pthread.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <memory>
#include <random>
#include <sstream>
#include <thread>
#include <vector>

#include "sim/parallel.h"
#include "sim/scene.h"
#include "sim/sim.h"
#include "sim/spatial_grid.h"

#ifndef UAVSIM_SOURCE_DIR
#define UAVSIM_SOURCE_DIR "."
#endif

namespace {

// the compiler that built these figures, in the benchmark's context (and its JSON): the two the
// build takes run the same simulation at different speeds (tools/build, README "Scale")
#define UAVSIM_BENCH_STR2(x) #x
#define UAVSIM_BENCH_STR(x) UAVSIM_BENCH_STR2(x)
#if defined(__clang__)
constexpr const char* kCompiler = "clang " UAVSIM_BENCH_STR(__clang_major__) "." UAVSIM_BENCH_STR(
    __clang_minor__) "." UAVSIM_BENCH_STR(__clang_patchlevel__);
#elif defined(__GNUC__)
constexpr const char* kCompiler = "gcc " __VERSION__;
#else
constexpr const char* kCompiler = "unknown";
#endif
const bool kCompilerInContext = [] {
  benchmark::AddCustomContext("compiler", kCompiler);
  return true;
}();

using namespace uavsim;

// make-swarm.py's no-conflict-at-start rule: a UAV that, flying straight on at 160 m/s, would
// come within 100 m of an earlier one within 2 s has its heading drawn again
constexpr double kSpeed = 160.0, kContact = 100.0, kClear = 2.0;
constexpr double kCell = 2 * kSpeed * kClear + kContact;

bool touches(const Eigen::Vector3d& pa, double ya, const Eigen::Vector3d& pb, double yb) {
  const Eigen::Vector3d p = pb - pa;
  const Eigen::Vector3d w = kSpeed * Eigen::Vector3d(std::cos(yb) - std::cos(ya),
                                                     std::sin(yb) - std::sin(ya), 0);
  const double w2 = w.squaredNorm();
  const double t = w2 > 0 ? std::clamp(-p.dot(w) / w2, 0.0, kClear) : 0.0;
  return (p + t * w).norm() < kContact;
}

void clear_starts(std::vector<UavSpec>& uavs, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> yaw(-3.141592653589793, 3.141592653589793);
  // the starts do not move, only headings are drawn again: one grid over them serves every UAV
  // (a pair farther apart than kCell cannot touch within kClear)
  std::vector<Eigen::Vector3d> at;
  for (const UavSpec& u : uavs) at.push_back(u.initial.pos_m);
  SpatialGrid grid;
  grid.build(at, at, kCell);
  const Eigen::Vector3d reach(kCell, kCell, 1e9);
  std::vector<int> near;
  for (std::size_t i = 0; i < uavs.size(); ++i) {
    KinState& u = uavs[i].initial;
    near.clear();
    grid.query(u.pos_m - reach, u.pos_m + reach, near);
    auto conflict = [&] {
      for (int j : near)
        if (j < static_cast<int>(i)) {
          const KinState& o = uavs[static_cast<std::size_t>(j)].initial;
          if (touches(o.pos_m, o.yaw_rad, u.pos_m, u.yaw_rad)) return true;
        }
      return false;
    };
    while (conflict()) u.yaw_rad = yaw(rng);
  }
}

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
  std::mt19937_64 redraw(12346);
  clear_starts(s.uavs, redraw);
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

// times every step; the simulator is built afresh (untimed) after `window` ticks, or when the
// scene ends. Tick 0 is stepped untimed: it sizes what grows on first use.
void run_ticks(benchmark::State& state, const Scene& scene, int threads, std::int64_t window) {
  const double before_mb = resident_mb();
  auto shared = std::make_shared<const Scene>(scene);
  SimOptions opts;
  opts.threads = threads;
  auto fresh = [&] {
    auto sim = std::make_unique<Simulator>(shared, opts);
    sim->step();
    return sim;
  };
  auto sim = fresh();
  state.counters["state_mb"] = resident_mb() - before_mb;
  std::int64_t in_window = 0;
  for (auto _ : state) {
    if (in_window == window || !sim->step()) {
      state.PauseTiming();
      sim.reset();
      sim = fresh();
      in_window = 0;
      state.ResumeTiming();
      sim->step();
    }
    ++in_window;
  }
  state.counters["ticks_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["uav_ticks_per_s"] = benchmark::Counter(
      static_cast<double>(state.iterations()) * scene.size(), benchmark::Counter::kIsRate);
}

void BM_Tick_PaperFig7_5uavs(benchmark::State& state) {
  static const Scene scene = load_scene(UAVSIM_SOURCE_DIR "/scenes/paper_fig7.json");
  run_ticks(state, scene, 1, -1);  // whole missions, restarted at the end
}
// Wall clock, not the calling thread's CPU time (Google Benchmark's default, and what its rate
// counters divide by): with other work on the machine the two part, and a tick's throughput is
// its wall clock. (On a quiet machine they agree: the calling thread waits for the workers by
// spinning.)
BENCHMARK(BM_Tick_PaperFig7_5uavs)->Unit(benchmark::kMicrosecond)->UseRealTime();

// the swarm window: 5 s of flight at dt 0.1 s, from the start (the same phase at every size:
// crossing traffic on the grid, before the UAVs reach their orbits)
constexpr std::int64_t kWindow = 50;

void BM_Tick_Swarm(benchmark::State& state) {
  const Scene scene = swarm_scene(static_cast<int>(state.range(0)));
  run_ticks(state, scene, static_cast<int>(state.range(1)), kWindow);
}
// Args: UAVs, threads. Iterations are whole windows: 20 of them for 10 UAVs, down to one for
// 10 000 and 100 000 UAVs
const bool kSwarmsRegistered = [] {
  for (const auto& [uavs, windows] :
       std::vector<std::pair<int, int>>{{10, 20}, {100, 8}, {1000, 2}, {10000, 1}, {100000, 1}})
    for (int threads : {1, 2})
      benchmark::RegisterBenchmark("BM_Tick_Swarm", BM_Tick_Swarm)
          ->Args({uavs, threads})
          ->ArgNames({"uavs", "threads"})
          ->Iterations(windows * kWindow)
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();  // as Figure 7's
  return true;
}();

// A cache line's round trip between the first two CPUs this process may run on: the benchmark
// thread pinned to one writes it, a thread pinned to the other answers, and each iteration is
// one write and its answer. A tick on two threads moves every UAV's data written on one core
// to the other a few times (the serial stages on the calling thread, teammates across the
// blocks' boundary), so the multi-thread rows follow this figure: on a shared host it depends
// on where the host put the two virtual CPUs (README, "Scale"). Skipped with fewer than two.
void BM_CoreRoundTrip(benchmark::State& state) {
  cpu_set_t allowed;
  CPU_ZERO(&allowed);
  if (sched_getaffinity(0, sizeof allowed, &allowed) != 0 || CPU_COUNT(&allowed) < 2) {
    state.SkipWithError("needs two CPUs");
    return;
  }
  int cpu[2] = {-1, -1};
  for (int c = 0, k = 0; c < CPU_SETSIZE && k < 2; ++c)
    if (CPU_ISSET(c, &allowed)) cpu[k++] = c;
  auto pin = [](int c) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(c, &one);
    return pthread_setaffinity_np(pthread_self(), sizeof one, &one) == 0;
  };
  // the line bounced, and a stop flag on a line of its own
  struct alignas(64) Line {
    std::atomic<std::int64_t> v{0};
  };
  Line ball, stop;
  std::thread partner([&] {
    if (!pin(cpu[1])) stop.v.store(2);
    std::int64_t seen = 0;
    while (stop.v.load(std::memory_order_acquire) == 0) {
      const std::int64_t x = ball.v.load(std::memory_order_acquire);
      if (x != seen && (x & 1)) {  // a serve: answer it
        ball.v.store(x + 1, std::memory_order_release);
        seen = x + 1;
      }
    }
  });
  const bool pinned = pin(cpu[0]);
  std::int64_t x = 0;
  for (auto _ : state) {
    ball.v.store(++x, std::memory_order_release);
    while (ball.v.load(std::memory_order_acquire) != x + 1) {
      if (stop.v.load(std::memory_order_relaxed) != 0) break;
    }
    ++x;
  }
  const bool partner_pinned = stop.v.exchange(1) == 0;
  partner.join();
  sched_setaffinity(0, sizeof allowed, &allowed);  // the benchmarks after this are not pinned
  if (!pinned || !partner_pinned) state.SkipWithError("could not pin the two threads");
  state.SetLabel("cpu" + std::to_string(cpu[0]) + "-cpu" + std::to_string(cpu[1]));
}
BENCHMARK(BM_CoreRoundTrip)->Unit(benchmark::kNanosecond)->Iterations(200000);

// One WorkerPool::run_blocks over n cheap items (`work` square roots each, on a 64-byte slot of
// its own), on 1 or 2 threads: what a tick's small per-UAV stages pay for the handover beyond
// half the 1-thread time (docs/performance.md, "The round after 8c1b287"). Args: items, work,
// threads.
void BM_PoolRunBlocks(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const int work = static_cast<int>(state.range(1));
  WorkerPool pool(static_cast<int>(state.range(2)));
  std::vector<double> slots(n * 8, 1.0);
  auto body = [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) {
      double x = slots[i * 8];
      for (int k = 0; k < work; ++k) x = std::sqrt(x + 1.0);
      slots[i * 8] = x;
    }
  };
  for (auto _ : state) pool.run_blocks(n, body);
  benchmark::DoNotOptimize(slots.data());
}
BENCHMARK(BM_PoolRunBlocks)
    ->ArgsProduct({{1000, 10000}, {1, 4}, {1, 2}})
    ->ArgNames({"items", "work", "threads"})
    ->Unit(benchmark::kMicrosecond)
    ->UseRealTime();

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
