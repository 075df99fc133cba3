// sim/metrics.h: what a run measures, as one table.
//
// Every run-level figure is a row of metric_defs(): its JSON key in metrics.json, its unit, how
// it accumulates, the `expect` key that bounds it in a scene file (and which way), its place in
// the run summary and whether sweeps tabulate it. metrics.json, the expect keys and their
// parsing, `uavsim check`'s rows, the run summary and the sweep's columns are all generated from
// the table, so a metric is added in one place: a field in Metrics (or UavMetrics), its
// accumulation in measure() (sim/metrics.cpp, called by the tick loop's measure stage), and a row.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "planner/mission.h"
#include "planner/ranges.h"

namespace uavsim {

struct Scene;

inline constexpr std::size_t kPhaseCount = kAllPhases.size();  // Phase values (planner/mission.h)

struct UavMetrics {
  double path_length_m = 0.0;
  std::optional<double> arrival_time_s;
  double max_yaw_rate_rps = 0.0;  // largest |yaw rate| commanded (effective, point-mass)
  double max_pitch_rate_rps = 0.0;
  double max_speed_mps = 0.0;
  double min_speed_mps = std::numeric_limits<double>::infinity();
  double min_separation_m = std::numeric_limits<double>::infinity();  // to any teammate
  // trend reversals: a trend entry going +1 -> -1 or -1 -> +1 from one tick to the next
  std::int64_t pitch_reversals = 0, yaw_reversals = 0;
  // per phase: ticks in it, and the more frequent of its pitch and yaw reversals there
  std::array<std::int64_t, kPhaseCount> phase_ticks{}, phase_pitch_reversals{},
      phase_yaw_reversals{};
  // Altitude discipline: once a UAV is within 5 m of its target's altitude it holds it; while
  // it holds and is not avoiding anything, its largest altitude error. Avoiding, or a new
  // target altitude, ends holding until it is within 5 m again.
  double max_altitude_error_m = 0.0;
  double max_loiter_altitude_error_m = 0.0;  // the same, in orbit over its target area
  bool lost = false;  // lost mid-flight (a lose event): not expected to arrive
  // a wingman's largest height above its slot in formation flight while the slot is clear of
  // terrain (kSlotClearOfTerrainM above it): climbing for terrain the slot does not meet
  double max_above_slot_m = 0.0;
  // measure()'s own state
  bool holding_altitude = false;
  double held_altitude_m = 0.0;
  std::int8_t last_f_pitch = 0, last_f_yaw = 0;

  // the largest reversal fraction (pitch or yaw) over phases of at least min_ticks ticks
  double max_reversal_fraction(std::int64_t min_ticks) const;
};

struct Metrics {
  std::int64_t ticks = 0;  // ticks simulated
  double sim_time_s = 0.0;
  double wall_time_s = 0.0;
  bool completed = false;   // false: interrupted or stopped by a numerical fault
  std::string stop_reason;  // why it ended early (empty when completed)

  // continuous-time separation over every pair within the scene's separation_watch_m
  double min_separation_m = std::numeric_limits<double>::infinity();
  std::pair<int, int> min_separation_pair{-1, -1};
  double min_separation_time_s = 0.0;
  int collisions = 0;           // UAV-UAV episodes (a pair closer than r_i + r_j)
  int terrain_collisions = 0;   // episodes of a UAV sphere touching terrain
  int obstacle_collisions = 0;  // episodes of a UAV sphere touching a static obstacle
  double min_terrain_clearance_m = std::numeric_limits<double>::infinity();  // height above ground
  std::int64_t constraint_violations = 0;  // ticks where any UAV exceeded a model limit
  int numerical_faults = 0;

  std::optional<double> assembly_time_s;  // the formation first assembled
  double formation_error_sq_sum = 0.0;    // over wingman-ticks in formation flight
  std::int64_t formation_error_samples = 0;
  double formation_error_max_m = 0.0;
  double max_above_slot_m() const;
  std::optional<double> reassembly_time_s;  // the longest reassembly after a UAV was lost

  std::vector<UavMetrics> per_uav;
  std::string trajectory_hash;  // over the state of every tick, "state64:<16 hex>" (run_format.h)

  double formation_error_rms_m() const;
  bool all_arrived() const;  // every UAV not lost reached its target area
  int expected_arrivals() const;  // UAVs not lost
  double max_trend_reversal_fraction() const;
  double max_altitude_error_m() const;
  double max_loiter_altitude_error_m() const;

  // metrics.json: the scene's identity, every metric_defs() row, per_uav (uav_metric_defs())
  nlohmann::json to_json(const Scene& scene) const;
  // to_json(scene).dump(2) + "\n", byte for byte, without the whole tree (per_uav is printed
  // one UAV at a time: sim/run_format.h, dump_with_array)
  std::string to_json_text(const Scene& scene) const;
  nlohmann::json to_json_head(const Scene& scene) const;  // to_json without per_uav (null)
  // the run-level rows alone (no names, no per-UAV list): JUnit properties
  nlohmann::json to_json_summary() const;
};

// a row's value in a run: none (null in metrics.json) or a number
struct MetricValue {
  bool has = false;
  double v = 0.0;
};

enum class ExpectOp : std::uint8_t { kNone, kAtMost, kAtLeast, kAllArrive };

struct MetricDef {
  const char* key;          // metrics.json key, e.g. "min_separation_m"
  const char* unit;         // "m", "s", "" ...
  const char* accumulates;  // how, in a sentence (docs)
  bool integral;            // a whole number
  MetricValue (*value)(const Metrics& m);
  const char* expect_key;   // the scene's expect key (nullptr: none)
  ExpectOp op;
  const char* group;        // the run summary's line it is on (nullptr: not in the summary)
  const char* label;        // its name on that line
  int precision;            // digits after the point in the summary
  bool in_sweep;            // a column of sweep.json and sweep.csv
  // where it happened (pair and time, missing UAVs), for check rows and the summary; may be null
  std::string (*where)(const Metrics& m, const Scene& s);
};

// every run-level metric, in the order metrics.json, check rows and the summary list them
std::span<const MetricDef> metric_defs();
// row d of metric_defs() for m as JSON: null when unmeasured or not finite, integral rows whole
nlohmann::json metric_json(const MetricDef& d, const Metrics& m);
// the row whose expect key is `key`, or null
const MetricDef* find_expect(const std::string& key);

struct UavMetricDef {
  const char* key;
  const char* unit;
  const char* doc;
  nlohmann::json (*value)(const UavMetrics& u);
};
std::span<const UavMetricDef> uav_metric_defs();

// "t=12.5 s, a-b" for the closest pair, "" when no pair was measured
std::string closest_pair_text(const Metrics& m, const Scene& s);

// The one-screen summary `uavsim run` prints (from the table), without the trailing newline.
std::string summary_text(const Scene& scene, const Metrics& m);

// ---- accumulation: what the tick loop's measure stage hands over ----

// the closest of a set of watched pairs: its separation, the pair (i < j) and when; d_m +inf: the
// set is empty. before() orders by (d, i, j), so the least of any split of a set into parts is
// the first closest pair in (i, j) order, whatever the split
struct ClosestPair {
  double d_m = std::numeric_limits<double>::infinity();
  int i = -1, j = -1;
  double when_s = 0;
  bool before(const ClosestPair& o) const {
    return d_m < o.d_m || (d_m == o.d_m && std::pair(i, j) < std::pair(o.i, o.j));
  }
};

// one tick of measurements: the state at t (after the plan stage), and what detect found over
// the tick just flown, [t - dt, t]
struct TickFacts {
  double t_s = 0;
  bool interval = false;  // false at t = 0: no tick flown yet
  // per UAV, at t
  std::span<const KinState> uav;
  std::span<const Target> target;
  std::span<const Phase> phase;
  std::span<const double> cmd_pitch_rate_rps, cmd_yaw_rate_rps;
  std::span<const Trend> trend;     // recorded trends (zero for the point-mass model)
  std::span<const std::uint8_t> avoiding;  // the controller said it steered clear of something
  bool assembled = false;                   // the formation is assembled (mission state)
  std::optional<double> reassembled_after_s;  // the longest re-assembly after a lose event so far
  // over [t - dt, t]
  std::span<const double> path_increment_m;
  bool violated = false;
  // the watched pairs' closest approaches: each UAV's least (+inf: it was watched with none),
  // and the closest pair of all
  std::span<const double> uav_min_separation_m;
  ClosestPair closest;
  // the least height above terrain of any UAV at t
  double min_agl_m = std::numeric_limits<double>::infinity();
  std::span<const double> target_agl_m;  // each UAV's target's height above terrain at t
};

// A slot this high above the terrain below it is clear of terrain: a wingman in it has no
// terrain to climb for (the APF's default terrain barrier acts below 200 m).
constexpr double kSlotClearOfTerrainM = 200.0;

// Adds one tick to m (every numeric metric; collision episodes are counted by the tick loop,
// which also reports them as events).
// `run` takes the per-UAV part (RangeRunner: the simulator's threads, each UAV on the one that
// owns it); the sums and extremes over UAVs are taken after it, in index order, so any split
// gives the same bits.
void accumulate(Metrics& m, const Scene& scene, const TickFacts& f, const RangeRunner& run = {});

}  // namespace uavsim
