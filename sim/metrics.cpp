#include "sim/metrics.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "models/model.h"
#include "sim/run_format.h"
#include "sim/scene.h"

namespace uavsim {

namespace {

constexpr std::int64_t kMinPhaseTicks = 100;  // a phase counts for reversal fractions from 10 s

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json();
}
template <class T>
nlohmann::json opt(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json();
}
MetricValue num(double v) { return {true, v}; }
MetricValue finite(double v) { return {std::isfinite(v), v}; }
MetricValue opt_value(const std::optional<double>& v) { return {v.has_value(), v.value_or(0.0)}; }

std::string arrivals_where(const Metrics& m, const Scene& s) {
  std::string missing;
  for (std::size_t i = 0; i < m.per_uav.size() && i < s.uavs.size(); ++i)
    if (!m.per_uav[i].arrival_time_s && !m.per_uav[i].lost) missing += (missing.empty() ? "" : ",") + s.uavs[i].id;
  return missing.empty() ? "" : "never arrived: " + missing;
}

std::string pair_where(const Metrics& m, const Scene& s) { return closest_pair_text(m, s); }

int arrived(const Metrics& m) {
  int a = 0;
  for (const auto& u : m.per_uav) a += u.arrival_time_s.has_value();
  return a;
}

// the table: one row per run-level metric
const MetricDef kDefs[] = {
    {"ticks", "", "ticks simulated", true, [](const Metrics& m) { return num(double(m.ticks)); },
     nullptr, ExpectOp::kNone, nullptr, nullptr, 0, false, nullptr},
    {"sim_time_s", "s", "simulated time reached", false,
     [](const Metrics& m) { return num(m.sim_time_s); }, nullptr, ExpectOp::kNone, nullptr,
     nullptr, 1, false, nullptr},
    {"min_separation_m", "m",
     "continuous-time closest approach over every tick's two exact half-steps, for every pair "
     "whose swept bounds come within separation_watch_m",
     false, [](const Metrics& m) { return num(m.min_separation_m); }, "min_separation_m",
     ExpectOp::kAtLeast, "separation", "min", 1, true, pair_where},
    {"collisions", "", "UAV-UAV episodes: a pair closer than r_i + r_j counts once until apart",
     true, [](const Metrics& m) { return num(m.collisions); }, "collisions", ExpectOp::kAtMost,
     "collisions", "uav", 0, true, pair_where},
    {"terrain_collisions", "", "episodes of a UAV sphere touching terrain (Bullet)", true,
     [](const Metrics& m) { return num(m.terrain_collisions); }, "terrain_collisions",
     ExpectOp::kAtMost, "collisions", "terrain", 0, true, nullptr},
    {"obstacle_collisions", "", "episodes of a UAV sphere touching a static obstacle (Bullet)",
     true, [](const Metrics& m) { return num(m.obstacle_collisions); }, "obstacle_collisions",
     ExpectOp::kAtMost, "collisions", "obstacle", 0, false, nullptr},
    {"min_terrain_clearance_m", "m", "lowest height above the terrain of any UAV at any tick",
     false, [](const Metrics& m) { return finite(m.min_terrain_clearance_m); },
     "min_terrain_clearance_m", ExpectOp::kAtLeast, "collisions", "min terrain clearance", 1,
     false, nullptr},
    {"constraint_violations", "", "ticks in which any UAV exceeded a Table 1 limit", true,
     [](const Metrics& m) { return num(double(m.constraint_violations)); },
     "constraint_violations", ExpectOp::kAtMost, "limits", "constraint violations", 0, false,
     nullptr},
    {"numerical_faults", "", "non-finite states caught (the run stops)", true,
     [](const Metrics& m) { return num(m.numerical_faults); }, nullptr, ExpectOp::kNone, "limits",
     "numerical faults", 0, false, nullptr},
    {"max_trend_reversal_fraction", "",
     "largest share of ticks, over UAVs, axes (pitch, yaw) and phases of >= 10 s, in which the "
     "trend entry reversed sign (+1 <-> -1) from the tick before",
     false, [](const Metrics& m) { return num(m.max_trend_reversal_fraction()); },
     "max_trend_reversal_fraction", ExpectOp::kAtMost, "limits", "trend reversals max", 4, false,
     nullptr},
    {"max_altitude_error_m", "m",
     "largest altitude error of a UAV holding its target's altitude and avoiding nothing",
     false, [](const Metrics& m) { return num(m.max_altitude_error_m()); },
     "max_altitude_error_m", ExpectOp::kAtMost, "altitude", "max error holding", 1, false,
     nullptr},
    {"max_loiter_altitude_error_m", "m", "the same, while orbiting a target area", false,
     [](const Metrics& m) { return num(m.max_loiter_altitude_error_m()); },
     "max_loiter_altitude_error_m", ExpectOp::kAtMost, "altitude", "in orbit", 1, false, nullptr},
    {"max_above_slot_m", "m",
     "largest height of a wingman above its slot in formation flight, while the slot is at "
     "least 200 m above the terrain below it",
     false, [](const Metrics& m) { return num(m.max_above_slot_m()); }, "max_above_slot_m",
     ExpectOp::kAtMost, "altitude", "above slot", 1, false, nullptr},
    {"assembly_time_s", "s",
     "first time every wingman was within assembly_tolerance_m of its slot and "
     "assembly_speed_tolerance_mps of its velocity",
     false, [](const Metrics& m) { return opt_value(m.assembly_time_s); }, "max_assembly_time_s",
     ExpectOp::kAtMost, "formation", "assembled at", 1, true, nullptr},
    {"formation_error_rms_m", "m", "RMS distance of wingmen to their slots in formation flight",
     false,
     [](const Metrics& m) {
       return MetricValue{m.formation_error_samples > 0, m.formation_error_rms_m()};
     },
     "max_formation_error_rms_m", ExpectOp::kAtMost, "formation", "error rms", 2, false, nullptr},
    {"formation_error_max_m", "m", "largest distance of a wingman to its slot in formation flight",
     false,
     [](const Metrics& m) {
       return MetricValue{m.formation_error_samples > 0, m.formation_error_max_m};
     },
     "max_formation_error_max_m", ExpectOp::kAtMost, "formation", "max", 2, false, nullptr},
    {"reassembly_time_s", "s",
     "the longest time, after a UAV was lost, until the re-slotted formation assembled again",
     false, [](const Metrics& m) { return opt_value(m.reassembly_time_s); },
     "max_reassembly_time_s", ExpectOp::kAtMost, "formation", "reassembly", 1, false, nullptr},
    {"arrivals", "", "UAVs that reached their target area", true,
     [](const Metrics& m) { return num(arrived(m)); }, "all_arrive", ExpectOp::kAllArrive,
     "arrivals", "", 0, true, arrivals_where},
};

}  // namespace

double UavMetrics::max_reversal_fraction(std::int64_t min_ticks) const {
  double f = 0;
  for (std::size_t p = 0; p < kPhaseCount; ++p) {
    if (phase_ticks[p] < min_ticks) continue;
    const double n = static_cast<double>(phase_ticks[p]);
    f = std::max({f, phase_pitch_reversals[p] / n, phase_yaw_reversals[p] / n});
  }
  return f;
}

double Metrics::formation_error_rms_m() const {
  return formation_error_samples ? std::sqrt(formation_error_sq_sum / formation_error_samples)
                                 : 0.0;
}

bool Metrics::all_arrived() const {
  for (const auto& u : per_uav)
    if (!u.arrival_time_s && !u.lost) return false;
  return !per_uav.empty();
}

int Metrics::expected_arrivals() const {
  int n = 0;
  for (const auto& u : per_uav) n += !u.lost;
  return n;
}

double Metrics::max_trend_reversal_fraction() const {
  double f = 0;
  for (const auto& u : per_uav) f = std::max(f, u.max_reversal_fraction(kMinPhaseTicks));
  return f;
}

double Metrics::max_altitude_error_m() const {
  double e = 0;
  for (const auto& u : per_uav) e = std::max(e, u.max_altitude_error_m);
  return e;
}

double Metrics::max_above_slot_m() const {
  double e = 0;
  for (const auto& u : per_uav) e = std::max(e, u.max_above_slot_m);
  return e;
}

double Metrics::max_loiter_altitude_error_m() const {
  double e = 0;
  for (const auto& u : per_uav) e = std::max(e, u.max_loiter_altitude_error_m);
  return e;
}

std::span<const MetricDef> metric_defs() { return kDefs; }

const MetricDef* find_expect(const std::string& key) {
  for (const MetricDef& d : kDefs)
    if (d.expect_key && key == d.expect_key) return &d;
  return nullptr;
}

namespace {

const UavMetricDef kUavDefs[] = {
    {"path_length_m", "m", "distance flown (exact half-steps)",
     [](const UavMetrics& u) { return nlohmann::json(u.path_length_m); }},
    {"arrival_time_s", "s", "when it reached its target area (null: never)",
     [](const UavMetrics& u) { return opt(u.arrival_time_s); }},
    {"max_yaw_rate_rps", "rad/s", "largest |yaw rate| commanded (effective, point mass)",
     [](const UavMetrics& u) { return nlohmann::json(u.max_yaw_rate_rps); }},
    {"max_pitch_rate_rps", "rad/s", "largest |pitch rate| commanded",
     [](const UavMetrics& u) { return nlohmann::json(u.max_pitch_rate_rps); }},
    {"min_speed_mps", "m/s", "lowest speed", [](const UavMetrics& u) { return finite_or_null(u.min_speed_mps); }},
    {"max_speed_mps", "m/s", "highest speed", [](const UavMetrics& u) { return nlohmann::json(u.max_speed_mps); }},
    {"min_separation_m", "m", "closest approach to any teammate (watched pairs)",
     [](const UavMetrics& u) { return finite_or_null(u.min_separation_m); }},
    {"trend_reversals", "", "pitch and yaw trend entries reversing sign tick to tick",
     [](const UavMetrics& u) {
       return nlohmann::json{{"pitch", u.pitch_reversals}, {"yaw", u.yaw_reversals}};
     }},
    {"max_trend_reversal_fraction", "", "over phases of >= 10 s (see the run-level row)",
     [](const UavMetrics& u) { return nlohmann::json(u.max_reversal_fraction(kMinPhaseTicks)); }},
    {"max_altitude_error_m", "m", "holding its target's altitude, avoiding nothing",
     [](const UavMetrics& u) { return nlohmann::json(u.max_altitude_error_m); }},
    {"max_loiter_altitude_error_m", "m", "the same, in orbit",
     [](const UavMetrics& u) { return nlohmann::json(u.max_loiter_altitude_error_m); }},
    {"max_above_slot_m", "m", "height above its slot in formation flight, the slot clear of terrain",
     [](const UavMetrics& u) { return nlohmann::json(u.max_above_slot_m); }},
};

std::string fixed(double v, int prec) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", prec, v);
  return b;
}

}  // namespace

std::span<const UavMetricDef> uav_metric_defs() { return kUavDefs; }

std::string closest_pair_text(const Metrics& m, const Scene& s) {
  if (m.min_separation_pair.first < 0) return "";
  char t[32];
  std::snprintf(t, sizeof t, "%.6g", m.min_separation_time_s);
  return std::string("t=") + t + " s, " + s.uavs[static_cast<std::size_t>(m.min_separation_pair.first)].id +
         "-" + s.uavs[static_cast<std::size_t>(m.min_separation_pair.second)].id;
}

nlohmann::json metric_json(const MetricDef& d, const Metrics& m) {
  const MetricValue v = d.value(m);
  if (!v.has || !std::isfinite(v.v)) return nullptr;
  if (d.integral) return static_cast<long long>(std::llround(v.v));
  return v.v;
}

nlohmann::json Metrics::to_json_summary() const {
  nlohmann::json j;
  for (const MetricDef& d : kDefs) j[d.key] = metric_json(d, *this);
  j["completed"] = completed;
  j["all_arrived"] = all_arrived();
  j["trajectory_hash"] = trajectory_hash;
  return j;
}

namespace {

// one entry of per_uav, into u (whose keys, when it held the last entry, are reused)
void uav_metrics_json(const Scene& scene, const UavMetrics& m, std::size_t i, nlohmann::json& u) {
  u["id"] = scene.uavs[i].id;
  for (const UavMetricDef& d : kUavDefs) u[d.key] = d.value(m);
}

}  // namespace

// metrics.json but its per_uav list (null in its place)
nlohmann::json Metrics::to_json_head(const Scene& scene) const {
  using nlohmann::json;
  json j = to_json_summary();
  j["scene"] = scene.name;
  j["model"] = model_name(scene.model);
  j["controller"] = scene.controller.type;
  j["avoidance"] = avoidance_name(scene.avoidance);
  j["seed"] = scene.seed;
  j["uavs"] = scene.uavs.size();
  j["dt_s"] = scene.dt_s;
  j["wall_time_s"] = wall_time_s;
  if (!completed) j["stop_reason"] = stop_reason;
  j["min_separation_pair"] = min_separation_pair.first < 0
                                 ? json()
                                 : json::array({scene.uavs[min_separation_pair.first].id,
                                                scene.uavs[min_separation_pair.second].id});
  j["min_separation_time_s"] = min_separation_pair.first < 0 ? json() : json(min_separation_time_s);
  j["separation_watch_m"] = scene.separation_watch_m;
  j["per_uav"] = nullptr;
  return j;
}

nlohmann::json Metrics::to_json(const Scene& scene) const {
  nlohmann::json j = to_json_head(scene);
  nlohmann::json per = nlohmann::json::array();
  for (std::size_t i = 0; i < per_uav.size(); ++i) {
    nlohmann::json u;
    uav_metrics_json(scene, per_uav[i], i, u);
    per.push_back(std::move(u));
  }
  j["per_uav"] = std::move(per);
  return j;
}

std::string Metrics::to_json_text(const Scene& scene) const {
  return dump_with_array(to_json_head(scene), "per_uav", per_uav.size(),
                         [&](std::size_t i, nlohmann::json& u) {
                           uav_metrics_json(scene, per_uav[i], i, u);
                         }) +
         "\n";
}

void accumulate(Metrics& m, const Scene& scene, const TickFacts& f, const RangeRunner& run) {
  const std::size_t n = f.uav.size();
  if (f.assembled && !m.assembly_time_s) m.assembly_time_s = f.t_s;
  if (f.reassembled_after_s) m.reassembly_time_s = f.reassembled_after_s;
  // each UAV's own metrics (by ranges of UAVs, perhaps on several threads: nothing here is
  // shared between UAVs)
  run_ranges(run, n, [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
      UavMetrics& u = m.per_uav[i];
      const KinState& k = f.uav[i];
      // the state at t and the command chosen at it
      u.max_yaw_rate_rps = std::max(u.max_yaw_rate_rps, std::abs(f.cmd_yaw_rate_rps[i]));
      u.max_pitch_rate_rps = std::max(u.max_pitch_rate_rps, std::abs(f.cmd_pitch_rate_rps[i]));
      u.max_speed_mps = std::max(u.max_speed_mps, k.speed_mps);
      u.min_speed_mps = std::min(u.min_speed_mps, k.speed_mps);
      const auto ph = static_cast<std::size_t>(f.phase[i]);
      ++u.phase_ticks[ph];
      if (f.phase[i] == Phase::kLost || f.phase[i] == Phase::kRemoved) u.lost = true;
      if (f.phase[i] == Phase::kLoiter && !u.arrival_time_s) u.arrival_time_s = f.t_s;
      const Trend tr = f.trend[i];
      if (tr.f_pitch * u.last_f_pitch < 0) {
        ++u.pitch_reversals;
        ++u.phase_pitch_reversals[ph];
      }
      if (tr.f_yaw * u.last_f_yaw < 0) {
        ++u.yaw_reversals;
        ++u.phase_yaw_reversals[ph];
      }
      u.last_f_pitch = tr.f_pitch;
      u.last_f_yaw = tr.f_yaw;
      // altitude discipline (see UavMetrics)
      const double z_target = f.target[i].pos_m.z();
      if (f.avoiding[i]) {
        u.holding_altitude = false;
      } else {
        if (u.holding_altitude && std::abs(z_target - u.held_altitude_m) > 5.0)
          u.holding_altitude = false;
        const double err = std::abs(k.pos_m.z() - z_target);
        if (!u.holding_altitude && err <= 5.0) {
          u.holding_altitude = true;
          u.held_altitude_m = z_target;
        }
        if (u.holding_altitude) {
          u.max_altitude_error_m = std::max(u.max_altitude_error_m, err);
          if (f.phase[i] == Phase::kLoiter)
            u.max_loiter_altitude_error_m = std::max(u.max_loiter_altitude_error_m, err);
        }
      }
      // a wingman in formation flight, after assembly: how far above its slot
      if (f.phase[i] == Phase::kFormation && f.target[i].kind == Target::Kind::kSlot &&
          i < f.target_agl_m.size() && f.target_agl_m[i] >= kSlotClearOfTerrainM)
        u.max_above_slot_m = std::max(u.max_above_slot_m, k.pos_m.z() - f.target[i].pos_m.z());
      if (f.interval) {  // the tick just flown
        u.path_length_m += f.path_increment_m[i];
        u.min_separation_m = std::min(u.min_separation_m, f.uav_min_separation_m[i]);
      }
    }
  });
  // formation error: wingmen in formation flight, after assembly, summed in index order (only
  // a mission with a formation has slots)
  if (scene.mission.has_formation())
    for (std::size_t i = 0; i < n; ++i) {
      if (f.phase[i] == Phase::kFormation && f.target[i].kind == Target::Kind::kSlot) {
        const double e = (f.uav[i].pos_m - f.target[i].pos_m).norm();
        m.formation_error_sq_sum += e * e;
        ++m.formation_error_samples;
        m.formation_error_max_m = std::max(m.formation_error_max_m, e);
      }
    }
  m.min_terrain_clearance_m = std::min(m.min_terrain_clearance_m, f.min_agl_m);
  if (!f.interval) return;
  if (f.violated) ++m.constraint_violations;
  if (f.closest.d_m < m.min_separation_m) {
    m.min_separation_m = f.closest.d_m;
    m.min_separation_pair = {f.closest.i, f.closest.j};
    m.min_separation_time_s = f.closest.when_s;
  }
}

std::string summary_text(const Scene& scene, const Metrics& m) {
  auto f1 = [](double v) { return fixed(v, 1); };
  std::string out;
  char b[256];
  std::snprintf(b, sizeof b, "scene      %s (%zu UAVs, model %s, controller %s, avoidance %s, dt %g s)\n",
                scene.name.c_str(), scene.size(), model_name(scene.model),
                scene.controller.type.c_str(), avoidance_name(scene.avoidance), scene.dt_s);
  out += b;
  std::snprintf(b, sizeof b, "simulated  %.1f s in %lld ticks, %.2f s wall (%.0f ticks/s)%s\n",
                m.sim_time_s, static_cast<long long>(m.ticks), m.wall_time_s,
                m.wall_time_s > 0 ? m.ticks / m.wall_time_s : 0.0,
                m.completed ? "" : ("  [STOPPED: " + m.stop_reason + "]").c_str());
  out += b;
  // one line per group, its rows in table order
  const bool formation = scene.mission.has_formation();
  bool targets = false;
  for (const auto& t : scene.mission.targets_m) targets = targets || t.has_value();
  const char* group = nullptr;
  std::string line;
  auto flush = [&] {
    if (group && !line.empty()) {
      std::snprintf(b, sizeof b, "%-10s %s\n", group, line.c_str());
      out += b;
    }
    line.clear();
  };
  for (const MetricDef& d : kDefs) {
    if (!d.group) continue;
    const std::string g = d.group;
    if (!group || g != group) {
      flush();
      group = d.group;
    }
    // rows that mean nothing for this scene stay out
    if ((g == "formation") && !formation) continue;
    if (std::string(d.key) == "reassembly_time_s" && !m.reassembly_time_s) continue;
    const MetricValue v = d.value(m);
    std::string text;
    if (std::string(d.key) == "assembly_time_s") {
      text = v.has ? "assembled at " + f1(v.v) + " s"
                   : "not assembled in " + f1(m.sim_time_s) + " s";
    } else if (std::string(d.key) == "arrivals") {
      text = targets ? std::to_string(static_cast<int>(v.v)) + " of " +
                           std::to_string(m.expected_arrivals()) +
                           (m.expected_arrivals() < static_cast<int>(scene.size()) ? " (not lost)" : "")
                     : "no target areas";
    } else {
      text = std::string(d.label) + " " +
             (v.has && std::isfinite(v.v) ? fixed(d.integral ? std::round(v.v) : v.v, d.precision) +
                                                (*d.unit ? std::string(" ") + d.unit : std::string())
                                          : std::string("-"));
      if (d.where && std::string(d.key) == "min_separation_m") {
        const std::string w = d.where(m, scene);
        if (!w.empty()) text += " (" + w + ")";
      }
    }
    line += (line.empty() ? "" : ", ") + text;
  }
  flush();
  out += "hash       " + m.trajectory_hash;
  return out;
}

}  // namespace uavsim
