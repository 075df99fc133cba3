// sim/metrics.h: what a run measured (written as DIR/metrics.json).
#pragma once

#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace uavsim {

struct Scene;

struct UavMetrics {
  double path_length_m = 0.0;
  std::optional<double> arrival_time_s;
  double max_yaw_rate_rps = 0.0;  // largest |yaw rate| commanded (effective, point-mass)
  double max_pitch_rate_rps = 0.0;
  double max_speed_mps = 0.0;
  double min_speed_mps = std::numeric_limits<double>::infinity();
  double min_separation_m = std::numeric_limits<double>::infinity();  // to any teammate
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

  std::optional<double> assembly_time_s;
  double formation_error_sq_sum = 0.0;  // over wingman-ticks in formation flight
  std::int64_t formation_error_samples = 0;
  double formation_error_max_m = 0.0;

  std::vector<UavMetrics> per_uav;
  std::string trajectory_hash;  // over the state of every tick, "state64:<16 hex>" (run_format.h)

  double formation_error_rms_m() const;
  bool all_arrived() const;
  nlohmann::json to_json(const Scene& scene) const;
  // the run-level figures alone (no per-UAV list, no names): JUnit properties, sweep rows
  nlohmann::json to_json_summary() const;
};

}  // namespace uavsim
