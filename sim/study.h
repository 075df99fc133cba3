// sim/study.h: the priority study (`uavsim study priority`): one scene flown under many
// avoidance priority orders, and under mutual avoidance and none, compared figure by figure.
//
// The paper (section 4.2) numbers the formation members before planning and lets each avoid only
// the members numbered before it; its section 6 leaves "the influences of ... different collision
// avoidance priority combinations" open. This is that experiment. In a formation the lead plane
// (UAV 0) stays first and the wingmen are permuted; a scene with no formation (a swarm) permutes
// every UAV and flies the orders under "priority_all" (the paper's rule for every pair: under the
// default "priority" rule strangers avoid mutually, where the order does not matter).
//
// Each run is the scene with its priority replaced by Priority::from_order(order); runs are
// independent, so the result is the same for any number of jobs or tick threads. Random orders
// are a pure function of (scene, count, seed): draw d of the study seed S seeds a std::mt19937_64
// with variant_seed(S, d) (sim/sweep.h), which drives a Fisher-Yates shuffle through our own
// unbiased integer mapping (std::uniform_int_distribution is implementation-defined); a draw equal
// to an earlier one is discarded, so the orders are distinct.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "planner/priority.h"
#include "sim/expect.h"
#include "sim/metrics.h"
#include "sim/scene.h"

namespace uavsim {

// at most this many permuted UAVs for "every order" (8! = 40320 runs)
inline constexpr int kMaxAllOrdersUavs = 8;
// at most this many random orders
inline constexpr int kMaxRandomOrders = 100000;

// the orders a study flies
struct StudyOrders {
  std::vector<std::vector<int>> orders;  // each a permutation of 0 .. n-1: orders[k][r] has rank r
  bool all = false;                      // every order of the permuted UAVs (else random ones)
  int fixed = 0;                         // leading UAVs held first: 1 (the lead plane) or 0
  std::uint64_t seed = 0;                // random orders: the study seed they were drawn from
};

// UAVs the study permutes: the wingmen in a formation, else every UAV
int permuted_uavs(const Scene& s);
// n! saturated at UINT64_MAX
std::uint64_t factorial_saturated(int n);

// Every order, lexicographic in the permuted UAVs' indices (the first is the scene order by
// index). InputError naming --orders when more than kMaxAllOrdersUavs UAVs would be permuted.
StudyOrders all_orders(const Scene& s);
// `count` distinct random orders drawn from `seed` (see above). InputError naming --orders when
// count is not in [1, min(kMaxRandomOrders, the number of orders)].
StudyOrders random_orders(const Scene& s, int count, std::uint64_t seed);
// uniform integer in [0, m) by rejection (m >= 1), one or more engine draws
std::uint64_t uniform_below(std::mt19937_64& g, std::uint64_t m);

// One figure of merit: the table the study's json, csv, aggregates and plot are built from.
struct StudyFigure {
  const char* name;        // json key, csv column
  const char* unit;        // "" for counts
  const char* meaning;     // one line, for the json and the plot
  bool higher_is_better;   // min separation; everything else is better lower
  bool integral;           // written as an integer
  // the figure of a run; nullopt when not measured (never assembled, not every UAV arrived,
  // no pair within separation_watch_m): an unmeasured figure ranks worst
  std::optional<double> (*value)(const Metrics&);
};
std::span<const StudyFigure> study_figures();

struct StudyRun {
  enum class Kind : std::uint8_t { kOrder, kMutual, kNone } kind = Kind::kOrder;
  int index = 0;           // kOrder: position in StudyOrders::orders; baselines: -1
  Avoidance avoidance = Avoidance::kPriority;
  std::vector<int> order;  // the priority order flown (baselines: the scene's, unused by them)
  Metrics metrics;
  std::vector<ExpectResult> rows;  // check_expectations of the run's scene
  bool pass = false;
};
const char* kind_name(StudyRun::Kind k);  // "order", "mutual", "none"

struct StudyResult {
  std::string scene_name;
  std::vector<std::string> ids;  // UAV ids by scene index
  std::vector<int> scene_order;  // the scene's own priority order
  StudyOrders orders;
  Avoidance ordered_avoidance = Avoidance::kPriority;
  double duration_s = 0, dt_s = 0;
  double contact_m = 0;          // the largest r_i + r_j: below it a pair has collided
  bool interrupted = false;      // a run was stopped: the result is incomplete, write nothing
  std::vector<StudyRun> runs;    // the orders, by index (all of them unless interrupted)
  std::optional<StudyRun> mutual, none;
};

using StudyProgressFn = std::function<void(int done, int total)>;

// Flies every order (under `ordered`: kPriority or kPriorityAll) and the two baselines on `jobs`
// threads, each run on `threads` tick threads (0: hardware threads / jobs). When *stop becomes
// true no new run starts and the result is marked interrupted. progress is serialised.
StudyResult run_priority_study(const Scene& base, const StudyOrders& orders, Avoidance ordered,
                               int jobs, int threads = 0, const std::atomic<bool>* stop = nullptr,
                               const StudyProgressFn& progress = {});

// DIR/study.json and DIR/study.csv (no wall times: identical for any jobs and threads)
nlohmann::json study_json(const StudyResult& r);
std::string study_csv(const StudyResult& r);

}  // namespace uavsim
