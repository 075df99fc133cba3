#include "sim/metrics.h"

#include <cmath>

#include "sim/scene.h"

namespace uavsim {

double Metrics::formation_error_rms_m() const {
  return formation_error_samples ? std::sqrt(formation_error_sq_sum / formation_error_samples)
                                 : 0.0;
}

bool Metrics::all_arrived() const {
  for (const auto& u : per_uav)
    if (!u.arrival_time_s) return false;
  return !per_uav.empty();
}

namespace {
nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}
template <class T>
nlohmann::json opt(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}
}  // namespace

nlohmann::json Metrics::to_json_summary() const {
  using nlohmann::json;
  json j;
  j["ticks"] = ticks;
  j["sim_time_s"] = sim_time_s;
  j["completed"] = completed;
  j["min_separation_m"] = finite_or_null(min_separation_m);
  j["collisions"] = collisions;
  j["terrain_collisions"] = terrain_collisions;
  j["obstacle_collisions"] = obstacle_collisions;
  j["min_terrain_clearance_m"] = finite_or_null(min_terrain_clearance_m);
  j["constraint_violations"] = constraint_violations;
  j["numerical_faults"] = numerical_faults;
  j["assembly_time_s"] = opt(assembly_time_s);
  j["formation_error_rms_m"] = formation_error_samples ? json(formation_error_rms_m()) : json();
  j["formation_error_max_m"] = formation_error_samples ? json(formation_error_max_m) : json();
  j["all_arrived"] = all_arrived();
  j["trajectory_hash"] = trajectory_hash;
  return j;
}

nlohmann::json Metrics::to_json(const Scene& scene) const {
  using nlohmann::json;
  json j;
  j["scene"] = scene.name;
  j["model"] = model_name(scene.model);
  j["avoidance"] = avoidance_name(scene.avoidance);
  j["seed"] = scene.seed;
  j["uavs"] = scene.uavs.size();
  j["ticks"] = ticks;
  j["dt_s"] = scene.dt_s;
  j["sim_time_s"] = sim_time_s;
  j["wall_time_s"] = wall_time_s;
  j["completed"] = completed;
  if (!completed) j["stop_reason"] = stop_reason;
  j["min_separation_m"] = finite_or_null(min_separation_m);
  j["min_separation_pair"] = min_separation_pair.first < 0
                                 ? json()
                                 : json::array({scene.uavs[min_separation_pair.first].id,
                                                scene.uavs[min_separation_pair.second].id});
  j["min_separation_time_s"] = min_separation_pair.first < 0 ? json() : json(min_separation_time_s);
  j["separation_watch_m"] = scene.separation_watch_m;
  j["collisions"] = collisions;
  j["terrain_collisions"] = terrain_collisions;
  j["obstacle_collisions"] = obstacle_collisions;
  j["min_terrain_clearance_m"] = finite_or_null(min_terrain_clearance_m);
  j["constraint_violations"] = constraint_violations;
  j["numerical_faults"] = numerical_faults;
  j["assembly_time_s"] = opt(assembly_time_s);
  j["formation_error_rms_m"] = formation_error_samples ? json(formation_error_rms_m()) : json();
  j["formation_error_max_m"] = formation_error_samples ? json(formation_error_max_m) : json();
  j["all_arrived"] = all_arrived();
  j["trajectory_hash"] = trajectory_hash;
  json per = json::array();
  for (std::size_t i = 0; i < per_uav.size(); ++i) {
    const UavMetrics& u = per_uav[i];
    per.push_back({{"id", scene.uavs[i].id},
                   {"path_length_m", u.path_length_m},
                   {"arrival_time_s", opt(u.arrival_time_s)},
                   {"max_yaw_rate_rps", u.max_yaw_rate_rps},
                   {"max_pitch_rate_rps", u.max_pitch_rate_rps},
                   {"min_speed_mps", finite_or_null(u.min_speed_mps)},
                   {"max_speed_mps", u.max_speed_mps},
                   {"min_separation_m", finite_or_null(u.min_separation_m)}});
  }
  j["per_uav"] = per;
  return j;
}

}  // namespace uavsim
