#include "sim/expect.h"

#include <cmath>
#include <cstdio>

namespace uavsim {

namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return v > 0 ? "inf" : "none";
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

}  // namespace

std::vector<ExpectResult> check_expectations(const Scene& s, const Metrics& m) {
  std::vector<ExpectResult> out;
  const Expectations& e = s.expect;
  auto at_most = [&](const char* name, std::optional<int> want, long long got,
                     std::string where = "") {
    if (want)
      out.push_back({name, "<= " + std::to_string(*want), std::to_string(got), std::move(where),
                     got <= *want});
  };
  auto at_least = [&](const char* name, std::optional<double> want, double got,
                      std::string where = "") {
    if (want) out.push_back({name, ">= " + num(*want), num(got), std::move(where), got >= *want});
  };
  if (!m.completed)
    out.push_back({"completed", "true", "false (" + m.stop_reason + ")", "", false});
  std::string pair_where;
  if (m.min_separation_pair.first >= 0)
    pair_where = "t=" + num(m.min_separation_time_s) + " s, " +
                 s.uavs[m.min_separation_pair.first].id + "-" +
                 s.uavs[m.min_separation_pair.second].id;
  at_most("collisions", e.collisions, m.collisions, pair_where);
  at_most("terrain_collisions", e.terrain_collisions, m.terrain_collisions);
  at_most("obstacle_collisions", e.obstacle_collisions, m.obstacle_collisions);
  at_most("constraint_violations", e.constraint_violations, m.constraint_violations);
  at_least("min_separation_m", e.min_separation_m, m.min_separation_m, pair_where);
  at_least("min_terrain_clearance_m", e.min_terrain_clearance_m, m.min_terrain_clearance_m);
  if (e.max_assembly_time_s)
    out.push_back({"assembly_time_s", "<= " + num(*e.max_assembly_time_s),
                   m.assembly_time_s ? num(*m.assembly_time_s) : "never", "",
                   m.assembly_time_s && *m.assembly_time_s <= *e.max_assembly_time_s});
  if (e.max_formation_error_rms_m)
    out.push_back({"formation_error_rms_m", "<= " + num(*e.max_formation_error_rms_m),
                   m.formation_error_samples ? num(m.formation_error_rms_m()) : "none", "",
                   m.formation_error_samples > 0 &&
                       m.formation_error_rms_m() <= *e.max_formation_error_rms_m});
  if (e.max_formation_error_max_m)
    out.push_back(
        {"formation_error_max_m", "<= " + num(*e.max_formation_error_max_m),
         m.formation_error_samples ? num(m.formation_error_max_m) : "none", "",
         m.formation_error_samples > 0 && m.formation_error_max_m <= *e.max_formation_error_max_m});
  if (e.all_arrive && *e.all_arrive) {
    std::string missing;
    int arrived = 0;
    for (std::size_t i = 0; i < m.per_uav.size(); ++i) {
      if (m.per_uav[i].arrival_time_s)
        ++arrived;
      else
        missing += (missing.empty() ? "" : ",") + s.uavs[i].id;
    }
    out.push_back({"arrivals", std::to_string(m.per_uav.size()), std::to_string(arrived),
                   missing.empty() ? "" : "never arrived: " + missing, missing.empty()});
  }
  return out;
}

bool all_pass(const std::vector<ExpectResult>& rows) {
  for (const auto& r : rows)
    if (!r.pass) return false;
  return true;
}

}  // namespace uavsim
