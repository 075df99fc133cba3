#include "sim/sweep.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "sim/number_text.h"
#include "sim/parallel.h"
#include "sim/runner.h"
#include "sim/sim.h"

namespace uavsim {

std::uint64_t splitmix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::uint64_t variant_seed(std::uint64_t sweep_seed, std::uint64_t index) {
  // two rounds so that neighbouring (seed, index) pairs land far apart
  return splitmix64(splitmix64(sweep_seed) ^ (index * 0x9e3779b97f4a7c15ull + 1));
}

double uniform_pm1(std::mt19937_64& g) {
  const double u = static_cast<double>(g() >> 11) * 0x1.0p-53;  // [0, 1), exact
  return 2.0 * u - 1.0;
}

const SweepSpec& sweep_spec(const Scene& s) {
  if (!s.sweep)
    throw InputError(
        s.file.string() +
        ": sweep: the scene has no \"sweep\" block (position_jitter_m, yaw_jitter_deg, "
        "speed_jitter_mps, min_start_separation_m, min_time_to_conflict_s, runs)");
  return *s.sweep;
}

Scene make_variant(const Scene& base, std::uint64_t seed) {
  const SweepSpec& sp = sweep_spec(base);
  Scene v = base;
  v.seed = seed;
  std::mt19937_64 g(seed);
  for (UavSpec& u : v.uavs) {
    KinState& k = u.initial;
    // draw order is part of the variant's definition: dx, dy, dz, dyaw, dspeed
    const double dx = uniform_pm1(g), dy = uniform_pm1(g), dz = uniform_pm1(g);
    const double dyaw = uniform_pm1(g), dv = uniform_pm1(g);
    k.pos_m += Eigen::Vector3d(dx * sp.position_jitter_m.x(), dy * sp.position_jitter_m.y(),
                               dz * sp.position_jitter_m.z());
    k.yaw_rad = wrap_angle(k.yaw_rad + dyaw * sp.yaw_jitter_deg * std::numbers::pi / 180.0);
    k.speed_mps = std::clamp(k.speed_mps + dv * sp.speed_jitter_mps, u.airframe.speed_min_mps,
                             u.airframe.speed_max_mps);
  }
  return v;
}

std::string infeasibility(const Scene& v, const SweepSpec& sp) {
  const std::size_t n = v.size();
  for (std::size_t i = 0; i < n; ++i) {
    const KinState& a = v.uavs[i].initial;
    const Eigen::Vector3d va = a.speed_mps * heading_vector(a.pitch_rad, a.yaw_rad);
    for (std::size_t j = i + 1; j < n; ++j) {
      const KinState& b = v.uavs[j].initial;
      const Eigen::Vector3d p = b.pos_m - a.pos_m;
      char msg[256];
      const double d0 = p.norm();
      if (d0 < sp.min_start_separation_m) {
        std::snprintf(msg, sizeof msg, "%s and %s start %.1f m apart (min_start_separation_m %g)",
                      v.uavs[i].id.c_str(), v.uavs[j].id.c_str(), d0, sp.min_start_separation_m);
        return msg;
      }
      // straight flight: separation p + w t; its minimum over [0, T]
      const Eigen::Vector3d w = b.speed_mps * heading_vector(b.pitch_rad, b.yaw_rad) - va;
      const double w2 = w.squaredNorm();
      const double T = sp.min_time_to_conflict_s;
      const double t = w2 > 0 ? std::clamp(-p.dot(w) / w2, 0.0, T) : 0.0;
      const double d = (p + t * w).norm();
      const double contact =
          v.uavs[i].airframe.collision_radius_m + v.uavs[j].airframe.collision_radius_m;
      if (d < contact) {
        std::snprintf(msg, sizeof msg,
                      "%s and %s flying straight on come within %.1f m (< %g m) at t=%.2f s "
                      "(min_time_to_conflict_s %g)",
                      v.uavs[i].id.c_str(), v.uavs[j].id.c_str(), d, contact, t, T);
        return msg;
      }
    }
  }
  return {};
}

int SweepRun::arrivals() const {
  int a = 0;
  for (const auto& u : metrics.per_uav) a += u.arrival_time_s.has_value();
  return a;
}

SweepResult run_sweep(const Scene& base, int runs, std::uint64_t sweep_seed, int jobs,
                      const std::atomic<bool>* stop, const SweepProgressFn& progress,
                      int threads, const SweepRunFn& on_run) {
  return run_sweep_share(base, runs, sweep_seed, jobs, SweepShare{}, stop, progress, threads,
                         on_run);
}

SweepResult run_sweep_share(const Scene& base, int runs, std::uint64_t sweep_seed, int jobs,
                            SweepShare share, const std::atomic<bool>* stop,
                            const SweepProgressFn& progress, int threads,
                            const SweepRunFn& on_run) {
  if (share.first < 0 || share.stride < 1)
    throw std::invalid_argument("run_sweep_share: first >= 0 and stride >= 1 are required");
  RunOptions ro;
  ro.stop = stop;
  ro.threads = threads > 0 ? threads : std::max(1, hardware_threads() / std::max(jobs, 1));
  const SweepSpec& sp = sweep_spec(base);
  SweepResult res;
  res.scene_name = base.name;
  res.sweep_seed = sweep_seed;
  res.runs_requested = runs;
  // this share's runs: first, first + stride, ...
  const int mine = runs > share.first ? (runs - share.first + share.stride - 1) / share.stride : 0;
  std::vector<std::optional<SweepRun>> slots(static_cast<std::size_t>(mine));
  std::atomic<bool> stopped{false};
  std::mutex progress_mu;
  int finished = 0;

  parallel_for(slots.size(), jobs, [&](std::size_t idx) {
    if (stop && stop->load()) {
      stopped = true;
      return false;
    }
    const int k = share.first + static_cast<int>(idx) * share.stride;
    SweepRun r;
    r.index = k;
    r.seed = variant_seed(sweep_seed, static_cast<std::uint64_t>(k));
    const Scene v = make_variant(base, r.seed);
    r.skip_reason = infeasibility(v, sp);
    if (r.skip_reason.empty()) {
      try {
        validate_scene(v);  // e.g. a start jittered out of its speed range or into a teammate
      } catch (const InputError& e) {
        r.skip_reason = e.what();
      }
    }
    r.feasible = r.skip_reason.empty();
    if (r.feasible) {
      r.metrics = run_headless(v, ro);
      if (!r.metrics.completed && r.metrics.stop_reason == "interrupted") {
        stopped = true;  // dropped: a partial run is not a sample
        return false;
      }
      r.done = true;
      r.rows = check_expectations(v, r.metrics);
      r.pass = all_pass(r.rows);
    }
    slots[idx] = std::move(r);
    if (progress || on_run) {
      std::lock_guard<std::mutex> lock(progress_mu);
      ++finished;
      if (on_run) on_run(*slots[idx]);
      if (progress) progress(finished, mine);
    }
    return true;
  });
  res.interrupted = stopped.load();
  for (auto& s : slots)
    if (s) res.runs.push_back(std::move(*s));
  return res;
}

SweepResult merge_sweep_shares(std::vector<SweepResult> shares) {
  SweepResult out;
  if (shares.empty()) return out;
  out.scene_name = shares.front().scene_name;
  out.sweep_seed = shares.front().sweep_seed;
  out.runs_requested = shares.front().runs_requested;
  for (SweepResult& s : shares) {
    out.interrupted = out.interrupted || s.interrupted;
    for (SweepRun& r : s.runs) out.runs.push_back(std::move(r));
  }
  std::sort(out.runs.begin(), out.runs.end(),
            [](const SweepRun& a, const SweepRun& b) { return a.index < b.index; });
  return out;
}

double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return std::nan("");
  if (p <= 0) return sorted.front();
  const double rank = std::ceil(p / 100.0 * static_cast<double>(sorted.size()));
  const auto i =
      static_cast<std::size_t>(std::clamp(rank, 1.0, static_cast<double>(sorted.size()))) - 1;
  return sorted[i];
}

namespace {

nlohmann::json percentiles(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  nlohmann::json j = nlohmann::json::object();
  for (double p : {0.0, 5.0, 50.0, 95.0}) {
    char key[8];
    std::snprintf(key, sizeof key, "p%d", static_cast<int>(p));
    j[key] = finite_or_null(percentile(v, p));
  }
  return j;
}

}  // namespace

std::string failing_figures(const std::vector<ExpectResult>& rows) {
  std::string s;
  for (const auto& row : rows)
    if (!row.pass) s += (s.empty() ? "" : ";") + row.figure;
  return s;
}

nlohmann::json sweep_json(const SweepResult& r) {
  using nlohmann::json;
  json runs = json::array();
  int feasible = 0, done = 0, with_collision = 0, passed = 0, assembled = 0;
  std::vector<double> sep, asm_t;
  for (const SweepRun& x : r.runs) {
    json j = {{"index", x.index}, {"seed", x.seed}, {"feasible", x.feasible}};
    if (!x.feasible) {
      j["skipped"] = x.skip_reason;
    } else {
      const Metrics& m = x.metrics;
      // the metrics table's sweep columns (sim/metrics.h)
      for (const MetricDef& d : metric_defs())
        if (d.in_sweep) j[d.key] = metric_json(d, m);
      j["completed"] = m.completed;
      j["pass"] = x.pass;
      j["failed"] = failing_figures(x.rows);
      j["trajectory_hash"] = m.trajectory_hash;
      ++feasible;
      ++done;
      with_collision += m.collisions > 0;
      passed += x.pass;
      sep.push_back(m.min_separation_m);
      if (m.assembly_time_s) {
        ++assembled;
        asm_t.push_back(*m.assembly_time_s);
      }
    }
    runs.push_back(std::move(j));
  }
  json agg = {
      {"runs", r.runs.size()},
      {"runs_requested", r.runs_requested},
      {"feasible", feasible},
      {"skipped", static_cast<int>(r.runs.size()) - feasible},
      {"passed", passed},
      {"failed", done - passed},
      {"with_collision", with_collision},
      {"collision_rate", feasible ? json(static_cast<double>(with_collision) / feasible) : json()},
      {"min_separation_m", percentiles(sep)},
      // over the feasible runs that assembled; "assembled" counts them
      {"assembled", assembled},
      {"assembly_time_s", percentiles(asm_t)}};
  return {{"scene", r.scene_name},
          {"sweep_seed", r.sweep_seed},
          {"interrupted", r.interrupted},
          {"aggregate", agg},
          {"runs", runs}};
}

std::string sweep_csv(const SweepResult& r) {
  std::ostringstream os;
  os << "index,seed,feasible";
  for (const MetricDef& d : metric_defs())
    if (d.in_sweep) os << ',' << d.key;
  os << ",pass,failed\n";
  for (const SweepRun& x : r.runs) {
    os << x.index << ',' << x.seed << ',' << (x.feasible ? 1 : 0);
    for (const MetricDef& d : metric_defs()) {
      if (!d.in_sweep) continue;
      os << ',';
      if (!x.feasible) continue;
      const MetricValue v = d.value(x.metrics);
      if (!v.has || !std::isfinite(v.v)) continue;
      if (d.integral)
        os << std::llround(v.v);
      else
        os << exact_text(v.v);
    }
    if (!x.feasible) {
      os << ",0,skipped\n";
      continue;
    }
    os << ',' << (x.pass ? 1 : 0) << ',' << failing_figures(x.rows) << '\n';
  }
  return os.str();
}

}  // namespace uavsim
