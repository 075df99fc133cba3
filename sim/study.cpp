#include "sim/study.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <limits>
#include <mutex>
#include <numeric>
#include <set>
#include <sstream>
#include <stdexcept>

#include "sim/number_text.h"
#include "sim/parallel.h"
#include "sim/run_format.h"
#include "sim/runner.h"
#include "sim/sweep.h"

namespace uavsim {

using nlohmann::json;

int permuted_uavs(const Scene& s) {
  const int n = static_cast<int>(s.size());
  return s.mission.has_formation() ? n - 1 : n;
}

std::uint64_t factorial_saturated(int n) {
  std::uint64_t f = 1;
  for (int k = 2; k <= n; ++k) {
    if (f > std::numeric_limits<std::uint64_t>::max() / static_cast<std::uint64_t>(k))
      return std::numeric_limits<std::uint64_t>::max();
    f *= static_cast<std::uint64_t>(k);
  }
  return f;
}

namespace {

// "9! = 362880", "100! (about 9.3e+157)"
std::string count_text(int m) {
  std::string s = std::to_string(m);
  s += "! ";
  if (m <= 20) {
    s += "= ";
    s += std::to_string(factorial_saturated(m));
  } else {
    char b[48];
    std::snprintf(b, sizeof b, "(about 1e%.0f)", std::lgamma(m + 1.0) / std::log(10.0));
    s += b;
  }
  return s;
}

std::string whom(const Scene& s) {
  return s.mission.has_formation() ? "the wingmen (the lead plane stays first)"
                                   : "every UAV (the scene has no formation)";
}

// the fixed head, then the permuted UAVs in index order
std::vector<int> identity(const Scene& s) {
  std::vector<int> o(s.size());
  std::iota(o.begin(), o.end(), 0);
  return o;
}

}  // namespace

StudyOrders all_orders(const Scene& s) {
  const int m = permuted_uavs(s);
  if (m > kMaxAllOrdersUavs) {
    std::string msg = "--orders all: ";
    msg += s.file.string();
    msg += ": the study permutes " + whom(s) + ": " + count_text(m) + " orders; every order is " +
           "possible for at most " + std::to_string(kMaxAllOrdersUavs) + " UAVs (" +
           count_text(kMaxAllOrdersUavs) + "); draw random ones with --orders N";
    throw InputError(msg);
  }
  StudyOrders r;
  r.all = true;
  r.fixed = static_cast<int>(s.size()) - m;
  std::vector<int> o = identity(s);
  do {
    r.orders.push_back(o);
  } while (std::next_permutation(o.begin() + r.fixed, o.end()));
  return r;
}

std::uint64_t uniform_below(std::mt19937_64& g, std::uint64_t m) {
  // reject the lowest 2^64 mod m draws, so every residue is equally likely
  const std::uint64_t threshold = (0 - m) % m;
  while (true) {
    const std::uint64_t x = g();
    if (x >= threshold) return x % m;
  }
}

StudyOrders random_orders(const Scene& s, int count, std::uint64_t seed) {
  const int m = permuted_uavs(s);
  const std::uint64_t possible = factorial_saturated(m);
  const std::uint64_t most = std::min<std::uint64_t>(kMaxRandomOrders, possible);
  if (count < 1 || static_cast<std::uint64_t>(count) > most) {
    std::string msg = "--orders: must lie in [1, " + std::to_string(most) + "] for " +
                      s.file.string() + ", got " + std::to_string(count);
    if (most == possible)
      msg += " (the study permutes " + whom(s) + ": " + count_text(m) +
             " orders; --orders all flies each once)";
    throw InputError(msg);
  }
  StudyOrders r;
  r.all = false;
  r.fixed = static_cast<int>(s.size()) - m;
  r.seed = seed;
  std::set<std::vector<int>> seen;
  // coupon collecting every one of k orders takes about k ln k draws: this bound is never met
  const std::uint64_t max_draws = 64 * static_cast<std::uint64_t>(count) + 1000000;
  for (std::uint64_t d = 0; r.orders.size() < static_cast<std::size_t>(count); ++d) {
    if (d >= max_draws) throw std::logic_error("random_orders: too many duplicate draws");
    std::mt19937_64 g(variant_seed(seed, d));
    std::vector<int> o = identity(s);
    // Fisher-Yates over the permuted tail
    for (int i = static_cast<int>(o.size()) - 1; i > r.fixed; --i) {
      const auto span = static_cast<std::uint64_t>(i - r.fixed + 1);
      const int j = r.fixed + static_cast<int>(uniform_below(g, span));
      std::swap(o[static_cast<std::size_t>(i)], o[static_cast<std::size_t>(j)]);
    }
    if (seen.insert(o).second) r.orders.push_back(std::move(o));
  }
  return r;
}

// ---- figures

namespace {

// a figure the metrics table defines (sim/metrics.cpp): the study reads it from there
std::optional<double> from_table(const char* key, const Metrics& m) {
  for (const MetricDef& d : metric_defs())
    if (std::strcmp(d.key, key) == 0) {
      const MetricValue v = d.value(m);
      if (!v.has || !std::isfinite(v.v)) return std::nullopt;
      return v.v;
    }
  throw std::logic_error(std::string("study: no metric ") + key + " in metric_defs()");
}
std::optional<double> fig_collisions(const Metrics& m) { return from_table("collisions", m); }
std::optional<double> fig_min_separation(const Metrics& m) {
  return from_table("min_separation_m", m);
}
std::optional<double> fig_assembly(const Metrics& m) { return from_table("assembly_time_s", m); }
std::optional<double> fig_formation_rms(const Metrics& m) {
  return from_table("formation_error_rms_m", m);
}
// the study's own: sums and maxima over UAVs the table keeps per UAV
std::optional<double> fig_path_length(const Metrics& m) {
  double sum = 0;  // in UAV order: the same bytes for any split
  for (const auto& u : m.per_uav) sum += u.path_length_m;
  return sum;
}
std::optional<double> fig_all_arrived(const Metrics& m) {
  if (!m.all_arrived()) return std::nullopt;
  double last = 0;
  for (const auto& u : m.per_uav)  // a lost UAV is not expected to arrive (all_arrived())
    if (u.arrival_time_s) last = std::max(last, *u.arrival_time_s);
  return last;
}

constexpr StudyFigure kFigures[] = {
    {"collisions", "", "UAV-UAV collision episodes (a pair closer than r_i + r_j)", false, true,
     fig_collisions},
    {"min_separation_m", "m", "smallest distance between any two UAVs (continuous time)", true,
     false, fig_min_separation},
    {"assembly_time_s", "s", "when every wingman first held its slot (null: never)", false, false,
     fig_assembly},
    {"formation_error_rms_m", "m", "wingmen's distance to their slots in formation flight, RMS",
     false, false, fig_formation_rms},
    {"path_length_m", "m", "distance flown by all UAVs together", false, false, fig_path_length},
    {"all_arrived_time_s", "s", "when the last UAV reached its target area (null: not all did; lost UAVs aside)",
     false, false, fig_all_arrived},
};

}  // namespace

std::span<const StudyFigure> study_figures() { return kFigures; }

const char* kind_name(StudyRun::Kind k) {
  switch (k) {
    case StudyRun::Kind::kOrder:
      return "order";
    case StudyRun::Kind::kMutual:
      return "mutual";
    case StudyRun::Kind::kNone:
      return "none";
  }
  return "?";
}

// ---- running

StudyResult run_priority_study(const Scene& base, const StudyOrders& orders, Avoidance ordered,
                               int jobs, int threads, const std::atomic<bool>* stop,
                               const StudyProgressFn& progress) {
  if (ordered != Avoidance::kPriority && ordered != Avoidance::kPriorityAll)
    throw std::invalid_argument("run_priority_study: orders fly under priority or priority_all");
  StudyResult res;
  res.scene_name = base.name;
  for (const UavSpec& u : base.uavs) res.ids.push_back(u.id);
  res.scene_order = base.priority.order;
  res.orders = orders;
  res.ordered_avoidance = ordered;
  res.duration_s = base.duration_s;
  res.dt_s = base.dt_s;
  {
    std::vector<double> r;
    for (const UavSpec& u : base.uavs) r.push_back(u.airframe.collision_radius_m);
    std::sort(r.rbegin(), r.rend());
    res.contact_m = r.size() > 1 ? r[0] + r[1] : 0.0;
  }

  RunOptions ro;
  ro.stop = stop;
  ro.threads = threads > 0 ? threads : std::max(1, hardware_threads() / std::max(jobs, 1));
  // work item 0 is the mutual baseline, 1 the one without avoidance, 2 + k order k: the
  // baselines start first, so they never trail at the end
  const std::size_t total = orders.orders.size() + 2;
  std::vector<std::optional<StudyRun>> slots(total);
  std::atomic<bool> stopped{false};
  std::mutex mu;
  std::exception_ptr error;
  int finished = 0;
  parallel_for(total, jobs, [&](std::size_t w) {
    if (stop && stop->load()) {
      stopped = true;
      return false;
    }
    StudyRun r;
    if (w < 2) {
      r.kind = w == 0 ? StudyRun::Kind::kMutual : StudyRun::Kind::kNone;
      r.index = -1;
      r.avoidance = w == 0 ? Avoidance::kMutual : Avoidance::kNone;
      r.order = base.priority.order;
    } else {
      r.index = static_cast<int>(w - 2);
      r.avoidance = ordered;
      r.order = orders.orders[w - 2];
    }
    try {
      Scene s = base;
      s.avoidance = r.avoidance;
      s.priority = Priority::from_order(r.order);
      r.metrics = run_headless(s, ro);
      if (!r.metrics.completed && r.metrics.stop_reason == "interrupted") {
        stopped = true;  // a partial run is not a result
        return false;
      }
      r.rows = check_expectations(s, r.metrics);
      r.pass = all_pass(r.rows);
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
      return false;
    }
    std::lock_guard<std::mutex> lock(mu);
    slots[w] = std::move(r);
    if (progress) progress(++finished, static_cast<int>(total));
    return true;
  });
  if (error) std::rethrow_exception(error);
  for (std::size_t w = 0; w < total; ++w)
    if (!slots[w]) res.interrupted = true;
  res.interrupted = res.interrupted || stopped.load();
  if (slots[0]) res.mutual = std::move(*slots[0]);
  if (slots[1]) res.none = std::move(*slots[1]);
  for (std::size_t w = 2; w < total; ++w)
    if (slots[w]) res.runs.push_back(std::move(*slots[w]));
  return res;
}

// ---- output

namespace {

int arrivals(const Metrics& m) {
  int a = 0;
  for (const auto& u : m.per_uav) a += u.arrival_time_s.has_value();
  return a;
}

json ids_of(const StudyResult& r, const std::vector<int>& order) {
  json a = json::array();
  for (int i : order) a.push_back(r.ids[static_cast<std::size_t>(i)]);
  return a;
}

json figure_json(const StudyFigure& f, const std::optional<double>& v) {
  if (!v || !std::isfinite(*v)) return json();
  if (f.integral) return json(static_cast<std::int64_t>(*v));
  return json(*v);
}

json run_json(const StudyResult& r, const StudyRun& x) {
  json j = {{"kind", kind_name(x.kind)}};
  if (x.kind == StudyRun::Kind::kOrder) j["index"] = x.index;
  j["avoidance"] = avoidance_name(x.avoidance);
  j["order"] = ids_of(r, x.order);
  j["scene_order"] = x.order == r.scene_order;
  for (const StudyFigure& f : study_figures()) j[f.name] = figure_json(f, f.value(x.metrics));
  const Metrics& m = x.metrics;
  j["arrivals"] = arrivals(m);
  j["terrain_collisions"] = m.terrain_collisions;
  j["obstacle_collisions"] = m.obstacle_collisions;
  j["constraint_violations"] = m.constraint_violations;
  j["completed"] = m.completed;
  if (!m.completed) j["stop_reason"] = m.stop_reason;
  j["pass"] = x.pass;
  j["failed"] = failing_figures(x.rows);
  j["trajectory_hash"] = m.trajectory_hash;
  return j;
}

// a strictly better than b (an unmeasured figure is worst; two unmeasured are equal)
bool better(const StudyFigure& f, const std::optional<double>& a, const std::optional<double>& b) {
  if (!a) return false;
  if (!b) return true;
  return f.higher_is_better ? *a > *b : *a < *b;
}
bool same(const std::optional<double>& a, const std::optional<double>& b) {
  return a.has_value() == b.has_value() && (!a || *a == *b);
}

json aggregate_json(const StudyResult& r, const StudyFigure& f) {
  const std::size_t n = r.runs.size();
  std::vector<std::optional<double>> v(n);
  for (std::size_t k = 0; k < n; ++k) v[k] = f.value(r.runs[k].metrics);
  // best first; ties (and unmeasured runs) by index
  std::vector<std::size_t> rank(n);
  std::iota(rank.begin(), rank.end(), 0);
  std::stable_sort(rank.begin(), rank.end(),
                   [&](std::size_t a, std::size_t b) { return better(f, v[a], v[b]); });
  int measured = 0;
  for (const auto& x : v) measured += x.has_value();
  json j = {{"unit", f.unit},
            {"better", f.higher_is_better ? "higher" : "lower"},
            {"meaning", f.meaning},
            {"measured", measured}};
  auto pick = [&](std::size_t k) {
    int ties = 0;
    for (const auto& x : v) ties += same(x, v[k]);
    return json{{"index", r.runs[k].index},
                {"order", ids_of(r, r.runs[k].order)},
                {"value", figure_json(f, v[k])},
                {"ties", ties}};
  };
  if (n) {
    j["best"] = pick(rank.front());
    // nearest-rank median, as percentile() takes p50
    j["median"] = pick(rank[(n + 1) / 2 - 1]);
    j["worst"] = pick(rank.back());
    const auto &b = v[rank.front()], &w = v[rank.back()];
    j["spread"] = b && w ? json(std::abs(*w - *b)) : json();
  } else {
    j["best"] = j["median"] = j["worst"] = j["spread"] = json();
  }
  for (std::size_t k = 0; k < n; ++k)
    if (r.runs[k].order == r.scene_order)
      j["scene_order"] = {{"index", r.runs[k].index}, {"value", figure_json(f, v[k])}};
  auto versus = [&](const std::optional<StudyRun>& base, const char* key) {
    if (!base) return;
    const std::optional<double> bv = f.value(base->metrics);
    int above = 0, equal = 0, below = 0;
    for (const auto& x : v) {
      if (better(f, x, bv))
        ++above;
      else if (same(x, bv))
        ++equal;
      else
        ++below;
    }
    j[key] = {{"value", figure_json(f, bv)},
              {"orders_better", above},
              {"orders_same", equal},
              {"orders_worse", below}};
  };
  versus(r.mutual, "mutual");
  versus(r.none, "none");
  return j;
}

}  // namespace

json study_json(const StudyResult& r) {
  json figures = json::array();
  json agg = json::object();
  for (const StudyFigure& f : study_figures()) {
    figures.push_back({{"name", f.name},
                       {"unit", f.unit},
                       {"better", f.higher_is_better ? "higher" : "lower"},
                       {"meaning", f.meaning}});
    agg[f.name] = aggregate_json(r, f);
  }
  const int m = static_cast<int>(r.ids.size()) - r.orders.fixed;
  json possible;
  if (m <= 20)
    possible = factorial_saturated(m);
  else if (std::isfinite(std::tgamma(m + 1.0)))
    possible = std::tgamma(m + 1.0);
  json fixed_ids = json::array(), permuted_ids = json::array();
  for (int i = 0; i < static_cast<int>(r.ids.size()); ++i)
    (i < r.orders.fixed ? fixed_ids : permuted_ids).push_back(r.ids[static_cast<std::size_t>(i)]);
  json runs = json::array();
  for (const StudyRun& x : r.runs) runs.push_back(run_json(r, x));
  json baselines = json::object();
  if (r.mutual) baselines["mutual"] = run_json(r, *r.mutual);
  if (r.none) baselines["none"] = run_json(r, *r.none);
  json orders = {{"mode", r.orders.all ? "all" : "random"},
                 {"count", r.orders.orders.size()},
                 {"possible", possible},
                 {"fixed", fixed_ids},
                 {"permuted", permuted_ids}};
  if (!r.orders.all) orders["seed"] = r.orders.seed;
  return {{"study", "priority"},
          {"scene", r.scene_name},
          {"avoidance", avoidance_name(r.ordered_avoidance)},
          {"duration_s", r.duration_s},
          {"dt_s", r.dt_s},
          {"contact_m", r.contact_m},
          {"interrupted", r.interrupted},
          {"scene_order", ids_of(r, r.scene_order)},
          {"orders", orders},
          {"figures", figures},
          {"aggregate", agg},
          {"baselines", baselines},
          {"runs", runs}};
}

std::string study_csv(const StudyResult& r) {
  std::ostringstream os;
  os << "kind,index,avoidance,order";
  for (const StudyFigure& f : study_figures()) os << ',' << f.name;
  os << ",arrivals,terrain_collisions,obstacle_collisions,constraint_violations,completed,pass,"
        "failed,trajectory_hash\n";
  auto row = [&](const StudyRun& x) {
    std::string order;
    for (int i : x.order) {
      if (!order.empty()) order += '>';
      order += r.ids[static_cast<std::size_t>(i)];
    }
    os << kind_name(x.kind) << ',';
    if (x.kind == StudyRun::Kind::kOrder) os << x.index;
    os << ',' << avoidance_name(x.avoidance) << ',' << csv_field(order);
    for (const StudyFigure& f : study_figures()) {
      os << ',';
      const std::optional<double> v = f.value(x.metrics);
      if (!v || !std::isfinite(*v)) continue;
      if (f.integral)
        os << static_cast<std::int64_t>(*v);
      else
        os << exact_text(*v);
    }
    const Metrics& m = x.metrics;
    os << ',' << arrivals(m) << ',' << m.terrain_collisions << ',' << m.obstacle_collisions << ','
       << m.constraint_violations << ',' << (m.completed ? 1 : 0) << ',' << (x.pass ? 1 : 0)
       << ',' << csv_field(failing_figures(x.rows)) << ',' << m.trajectory_hash << '\n';
  };
  for (const StudyRun& x : r.runs) row(x);
  if (r.mutual) row(*r.mutual);
  if (r.none) row(*r.none);
  return os.str();
}

}  // namespace uavsim
