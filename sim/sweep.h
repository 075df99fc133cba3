// sim/sweep.h: randomized variants of a scene (`uavsim sweep`, `uavsim run --variant`).
//
// A variant is the scene with every UAV's start position, heading and speed jittered uniformly
// within the scene's `sweep` block. It is a pure function of (scene, variant seed): the seed
// drives a std::mt19937_64 (whose output sequence the standard specifies) through our own
// uniform mapping (std::uniform_real_distribution is implementation-defined), so a variant seed
// printed by one build replays the same variant on any other. Draw order: for each UAV in scene
// order, dx, dy, dz, dyaw, dspeed.
//
// Variant seeds of a sweep come from the sweep seed S and the run index k by splitmix64, so run k
// does not depend on how many runs or threads there are.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "sim/expect.h"
#include "sim/metrics.h"
#include "sim/scene.h"

namespace uavsim {

// splitmix64 finaliser (Steele, Lea, Flood 2014): a bijective 64-bit mix
std::uint64_t splitmix64(std::uint64_t x);
// seed of run `index` of a sweep with seed `sweep_seed`
std::uint64_t variant_seed(std::uint64_t sweep_seed, std::uint64_t index);
// uniform in [-1, 1) from the top 53 bits of one engine draw
double uniform_pm1(std::mt19937_64& g);

// The sweep block of `s`, or InputError naming the file when it has none.
const SweepSpec& sweep_spec(const Scene& s);

// `base` with its starts jittered by variant `seed` (which also becomes the scene's seed).
// Speeds are clamped to each airframe's range, yaws wrapped. Not validated: see check_variant.
Scene make_variant(const Scene& base, std::uint64_t seed);

// Feasibility of a variant's starts: every pair at least min_start_separation_m apart, and no
// pair flying straight on at its start velocity closer than r_i + r_j within
// min_time_to_conflict_s. Empty when feasible, else why not (naming the pair).
std::string infeasibility(const Scene& variant, const SweepSpec& spec);

// one run of a sweep
struct SweepRun {
  int index = 0;
  std::uint64_t seed = 0;
  bool feasible = false;
  std::string skip_reason;         // when not feasible
  bool done = false;               // ran to its end (false: skipped, or not reached before a stop)
  Metrics metrics;                 // when done
  std::vector<ExpectResult> rows;  // check_expectations of the variant
  bool pass = false;               // feasible, done and every expectation met
  int arrivals() const;
};

struct SweepResult {
  std::string scene_name;
  std::uint64_t sweep_seed = 0;
  int runs_requested = 0;
  bool interrupted = false;
  std::vector<SweepRun> runs;  // by index; runs not reached before a stop are absent
};

using SweepProgressFn = std::function<void(int done, int total)>;
// sees each run as it finishes (from worker threads, serialised with progress, before it)
using SweepRunFn = std::function<void(const SweepRun& run)>;

// Runs `runs` variants of `base` on `jobs` threads. Deterministic for any jobs: each run
// depends only on (base, sweep_seed, index). When *stop becomes true, no new run starts, runs in
// flight are dropped and the result holds the runs that finished (interrupted = true).
// progress is called from worker threads, serialised.
// threads: each run's tick threads (0: hardware threads / jobs, at least 1).
SweepResult run_sweep(const Scene& base, int runs, std::uint64_t sweep_seed, int jobs,
                      const std::atomic<bool>* stop = nullptr,
                      const SweepProgressFn& progress = {}, int threads = 0,
                      const SweepRunFn& on_run = {});

// Which runs of a sweep one process takes: k = first, first + stride, ... (`mpirun`: rank r of P
// takes first = r, stride = P). Run k's result does not depend on who runs it.
struct SweepShare {
  int first = 0;
  int stride = 1;
};
// run_sweep over the runs of `share` only; progress counts them (total: their number). The
// result's runs are by index, a subset of 0 .. runs-1; merge the shares with merge_sweep_shares.
SweepResult run_sweep_share(const Scene& base, int runs, std::uint64_t sweep_seed, int jobs,
                            SweepShare share, const std::atomic<bool>* stop = nullptr,
                            const SweepProgressFn& progress = {}, int threads = 0,
                            const SweepRunFn& on_run = {});
// the shares' runs together, sorted by index (interrupted when any share was)
SweepResult merge_sweep_shares(std::vector<SweepResult> shares);

// nearest-rank percentile of sorted values (p in [0, 100]; p = 0 is the minimum); NaN when empty
double percentile(const std::vector<double>& sorted, double p);

// the figures of failed rows, ";"-separated (sweep.json/csv "failed")
std::string failing_figures(const std::vector<ExpectResult>& rows);

// DIR/sweep.json and DIR/sweep.csv contents (no wall times: identical for any jobs)
nlohmann::json sweep_json(const SweepResult& r);
std::string sweep_csv(const SweepResult& r);

}  // namespace uavsim
