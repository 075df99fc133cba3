#include "planner/apf_planner.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>
#include <type_traits>

#include "models/pointmass.h"
#include "models/trig.h"
#include "planner/attraction.h"
#include "planner/formation.h"
#include "planner/geometry.h"
#include "planner/priority.h"

namespace uavsim {

using attraction::attraction_sq;
using attraction::desired_part;
using attraction::DesiredPart;
#if defined(__SSE2__)
using lanes::Lanes;
#endif

namespace {

constexpr double kBig = 1e9;
const ApfParams kDefaults{};

const Field<ApfParams> kFields[] = {
    {{"horizon_s", "s", kDefaults.horizon_s, 0, 60, true, false,
      "each candidate command is held this long in the prediction"},
     &ApfParams::horizon_s},
    {{"sample_dt_s", "s", kDefaults.sample_dt_s, 0, 10, true, false,
      "spacing of predicted samples (closest approach is computed between them)"},
     &ApfParams::sample_dt_s},
    {{"terrain_lookahead_s", "s", kDefaults.terrain_lookahead_s, 0, 120, false, false,
      "terrain is also checked this far ahead, along the predicted route (or straight on)"},
     &ApfParams::terrain_lookahead_s},
    {{"slot_gain_per_s", "1/s", kDefaults.slot_gain_per_s, 0, 100, true, false,
      "proportional attraction of a wingman to its slot"},
     &ApfParams::slot_gain_per_s},
    {{"max_correction_mps", "m/s", kDefaults.max_correction_mps, 0, kBig, true, false,
      "cap on the attraction term"},
     &ApfParams::max_correction_mps},
    {{"slot_integral_gain_per_s2", "1/s^2", kDefaults.slot_integral_gain_per_s2, 0, 100, true,
      false, "integral attraction (removes the offset heading quantisation leaves)"},
     &ApfParams::slot_integral_gain_per_s2},
    {{"slot_integral_zone_m", "m", kDefaults.slot_integral_zone_m, 0, kBig, true, false,
      "the integral runs only this close to the slot"},
     &ApfParams::slot_integral_zone_m},
    {{"slot_integral_max_mps", "m/s", kDefaults.slot_integral_max_mps, 0, kBig, true, false,
      "cap on the integral term"},
     &ApfParams::slot_integral_max_mps},
    {{"separation_margin_m", "m", kDefaults.separation_margin_m, 0, kBig, true, false,
      "teammate repulsion acts within r_i + r_j + margin ..."},
     &ApfParams::separation_margin_m},
    {{"closing_margin_s", "s", kDefaults.closing_margin_s, 0, 60, false, false,
      "... plus this many seconds of the pair's relative speed"},
     &ApfParams::closing_margin_s},
    {{"stranger_margin_m", "m", kDefaults.stranger_margin_m, 0, kBig, true, false,
      "separation_margin_m for strangers (no common formation): they have no slots to keep, so "
      "they keep wider apart"},
     &ApfParams::stranger_margin_m},
    {{"obstacle_margin_m", "m", kDefaults.obstacle_margin_m, 0, kBig, true, false,
      "obstacle repulsion acts within r_i + margin"},
     &ApfParams::obstacle_margin_m},
    {{"terrain_clearance_m", "m", kDefaults.terrain_clearance_m, 0, kBig, true, false,
      "terrain repulsion acts below this height above ground"},
     &ApfParams::terrain_clearance_m},
    {{"repulsion_weight", "", kDefaults.repulsion_weight, 0, kBig, true, false, "barrier weight"},
     &ApfParams::repulsion_weight},
    {{"collision_weight", "", kDefaults.collision_weight, 0, kBig, true, false,
      "penalty for a predicted contact"},
     &ApfParams::collision_weight},
    {{"loiter_gain", "", kDefaults.loiter_gain, 0, 100, true, false,
      "radial attraction onto an orbit"},
     &ApfParams::loiter_gain},
    {{"climb_gain_per_s", "1/s", kDefaults.climb_gain_per_s, 0, 100, true, false,
      "vertical attraction onto an orbit's altitude"},
     &ApfParams::climb_gain_per_s},
    {{"reversal_cost", "", kDefaults.reversal_cost, 0, 1e9, false, false,
      "cost per trend entry reversing its sign from the last tick (+1 <-> -1); 0: none"},
     &ApfParams::reversal_cost},
    {{"stranger_reversal_cost", "", kDefaults.stranger_reversal_cost, 0, 1e9, false, false,
      "reversal_cost while a stranger is in conflict (without it, two strangers planning against "
      "each other's last command flip their turns together, tick after tick)"},
     &ApfParams::stranger_reversal_cost},
    {{"stranger_sense_cost", "", kDefaults.stranger_sense_cost, 0, 1e9, false, false,
      "strangers in conflict: cost of a candidate's yaw and pitch away from the resolution "
      "senses (turn away from the side the other passes on, right when dead ahead; the one above "
      "climbs, the one below descends); 0: none"},
     &ApfParams::stranger_sense_cost},
};


// (attraction, tie rank) in ascending order, as std::pair's < orders them (written out: the
// C++20 pair goes through <=>, a partial ordering of doubles, at several times the cost)
bool ranks_before(const std::pair<double, int>& x, const std::pair<double, int>& y) {
  return x.first < y.first || (x.first == y.first && x.second < y.second);
}

// the index in all_trends() of trend t with its yaw entry negated (its mirror image)
const std::array<int, 27> kYawMirror = [] {
  std::array<int, 27> m{};
  const auto& tr = all_trends();
  for (std::size_t a = 0; a < tr.size(); ++a)
    for (std::size_t b = 0; b < tr.size(); ++b)
      if (tr[b] == Trend{tr[a].f_l, tr[a].f_pitch, static_cast<std::int8_t>(-tr[a].f_yaw)})
        m[a] = static_cast<int>(b);
  return m;
}();
int yaw_mirror(int t) { return kYawMirror[static_cast<std::size_t>(t)]; }

// Ties go to the first trend in all_trends() order, read with yaw turned towards the side the
// UAV wants to go (`right`): trend index t's tie rank (the mirror is its own inverse, so this
// also maps a rank back to its trend)
int tie_rank(int t, bool right) { return right ? yaw_mirror(t) : t; }

// Totals this close are a tie, which the tie rank decides: two trends whose costs are equal in
// exact arithmetic (a level UAV at its target altitude climbing or diving the same) come out a
// few ulps apart, and which way rounding went must not choose between them
double tie_width(double cost) { return std::isfinite(cost) ? 1e-10 * (1.0 + std::abs(cost)) : 0.0; }

// Items 0 .. n-1 in two passes over each block of 32: keep(k), a cheap test, for every item of
// the block without a branch on its answers (which follow no pattern a predictor learns), each
// item written and counted only if it passes; then visit(k) for the kept ones in index order,
// the same items in the same order as one pass. A visit returning true ends it all (true).
template <class Keep, class Visit>
[[gnu::always_inline]] inline bool kept_in_blocks(std::size_t n, Keep&& keep, Visit&& visit) {
  constexpr std::size_t kBlock = 32;
  std::array<std::uint8_t, kBlock> kept_k;
  for (std::size_t b0 = 0; b0 < n; b0 += kBlock) {
    const std::size_t b1 = std::min(n, b0 + kBlock);
    std::size_t kept = 0;
    for (std::size_t k = b0; k < b1; ++k) {
      kept_k[kept] = static_cast<std::uint8_t>(k - b0);
      kept += static_cast<std::size_t>(keep(k));
    }
    for (std::size_t q = 0; q < kept; ++q)
      if (visit(b0 + kept_k[q])) return true;
  }
  return false;
}

}  // namespace

std::span<const Field<ApfParams>> apf_fields() { return kFields; }

int ApfParams::samples() const {
  return std::clamp(static_cast<int>(std::lround(horizon_s / sample_dt_s)), 1, kMaxSamples);
}

int ApfParams::terrain_samples() const {
  return std::max(0, static_cast<int>(std::lround(terrain_lookahead_s / sample_dt_s)) - samples());
}

std::string ApfParams::validate() const {
  if (std::string e = check_ranges(apf_fields(), *this); !e.empty()) return e;
  if (horizon_s / sample_dt_s > kMaxSamples + 0.5)
    return "horizon_s: at most " + std::to_string(kMaxSamples) +
           " samples (horizon_s / sample_dt_s)";
  if (horizon_s < sample_dt_s) return "horizon_s: must be >= sample_dt_s";
  if (terrain_lookahead_s / sample_dt_s > 4 * kMaxSamples)
    return "terrain_lookahead_s: at most " + std::to_string(4 * kMaxSamples) + " samples";
  return {};
}

ApfPlanner::ApfPlanner(const ApfParams& p)
    : p_(p), n_samples_(p.samples()), n_terrain_(p.terrain_samples()) {}

void ApfPlanner::reset(const ControllerSetup& setup) {
  setup_ = setup;
  speed_now_max_ = setup.max_speed_mps;  // until the first tick says
  max_accel_up_ = 0;
  for (const Airframe& a : setup.airframes) max_accel_up_ = std::max(max_accel_up_, a.accel_up_mps2);
  // one primitive table per distinct airframe: UAVs of one type share it
  tables_.clear();
  table_of_.assign(static_cast<std::size_t>(setup.uavs), 0);
  for (std::size_t i = 0; i < setup.airframes.size(); ++i) {
    const Airframe& a = setup.airframes[i];
    std::size_t t = 0;
    const std::vector<double> va = values_of(airframe_fields(), a);
    while (t < tables_.size() && values_of(airframe_fields(), tables_[t].airframe()) != va) ++t;
    if (t == tables_.size()) tables_.emplace_back(a, p_.sample_dt_s, setup.dt_s);
    table_of_[i] = static_cast<int>(t);
  }
  slot_integral_.assign(static_cast<std::size_t>(setup.uavs), Eigen::Vector3d::Zero());
  last_.assign(static_cast<std::size_t>(setup.uavs), Trend{});
  scratch_.assign(static_cast<std::size_t>(std::max(setup.workers, 1)), Scratch{});
  for (Scratch& s : scratch_) {
    s.neighbours.reserve(256);
    s.neighbour_margin.reserve(256);
    s.neighbour_yaw_sense.reserve(256);
    s.neighbour_box.reserve(256);
    s.neighbour_reach_sq.reserve(256);
    s.obstacles.reserve(64);
    s.target_ahead.reserve(4 * static_cast<std::size_t>(ApfParams::kMaxSamples) + 1);
  }
}

PredictionGrid ApfPlanner::grid() const {
  PredictionGrid g;
  g.sample_dt_s = p_.sample_dt_s;
  g.samples = p_.samples();
  return g;
}

void ApfPlanner::begin_tick(const TickView& v) {
  // the fastest UAV now bounds every teammate's reach over the horizon
  double vmax = 0;
  for (const KinState& k : v.states) vmax = std::max(vmax, k.speed_mps);
  speed_now_max_ = vmax;
}

// Everything that can matter to a decision lies within this distance of the UAV: a
// teammate passes the gap filter in decide() only within reach_i + reach_j + r_i + r_j + margin,
// each reach (v + a_up H) H, the margin growing with the closing speed <= v_i + v_j; an obstacle
// counts within reach_i + r_i + obstacle_margin_m.
double ApfPlanner::interaction_radius_m(const KinState& s, const Airframe& a) const {
  const double H = p_.horizon_s;
  const double reach_i = (s.speed_mps + a.accel_up_mps2 * H) * H;
  const double reach_j = (speed_now_max_ + max_accel_up_ * H) * H;
  const double teammate = reach_j + setup_.max_radius_m +
                          std::max(p_.separation_margin_m, p_.stranger_margin_m) +
                          p_.closing_margin_s * (s.speed_mps + speed_now_max_);
  return reach_i + a.collision_radius_m + std::max(teammate, p_.obstacle_margin_m);
}

namespace {

// each direction of the fan at speed v (Eigen's v * dir) into out's entries at .. at + 11, and
// its level horizontal velocity v (cos psi, sin psi) into level's x and y there, in lanes where
// they are there (stored whole, as the attraction lanes read them back)
template <std::size_t N>
void fan_velocities(const PrimitiveTable::TickFan& fan, double v, PrimitiveTable::Rows<N>& out,
                    PrimitiveTable::Rows<N>& level, std::size_t at) {
  constexpr std::size_t kRow = PrimitiveTable::kFanPadded;
  static_assert(N >= kRow);
  UAVSIM_ASSERT(at + kRow <= N);
#if defined(__SSE2__)
  using V = lanes::Wide;
  const V s = lanes::splat<V>(v);
  for (std::size_t q = 0; q < kRow; q += sizeof(V) / sizeof(double)) {
    lanes::vstore(out.x + at + q, lanes::vmul(s, lanes::vload<V>(fan.dir.x + q)));
    lanes::vstore(out.y + at + q, lanes::vmul(s, lanes::vload<V>(fan.dir.y + q)));
    lanes::vstore(out.z + at + q, lanes::vmul(s, lanes::vload<V>(fan.dir.z + q)));
    lanes::vstore(level.x + at + q, lanes::vmul(s, lanes::vload<V>(fan.head_x + q)));
    lanes::vstore(level.y + at + q, lanes::vmul(s, lanes::vload<V>(fan.head_y + q)));
  }
#else
  for (std::size_t q = 0; q < kRow; ++q) {
    out.set(at + q, v * fan.dir.at(q));
    level.x[at + q] = v * fan.head_x[q];
    level.y[at + q] = v * fan.head_y[q];
  }
#endif
}

// f(std::integral_constant<Target::Kind, k>{}): the one switch over target kinds for the
// planner's per-kind templates
template <class F>
decltype(auto) with_kind(Target::Kind k, F&& f) {
  using K = Target::Kind;
  switch (k) {
    case K::kSlot:
      return f(std::integral_constant<K, K::kSlot>{});
    case K::kArea:
      return f(std::integral_constant<K, K::kArea>{});
    case K::kLoiter:
      return f(std::integral_constant<K, K::kLoiter>{});
    case K::kVelocity:
      break;
  }
  return f(std::integral_constant<K, K::kVelocity>{});
}

}  // namespace

// v_des for a target of kind K, resolved at compile time for the attraction pass (27 calls a
// decision); desired_velocity() dispatches on the kind at run time
template <Target::Kind K>
[[gnu::always_inline]] inline Eigen::Vector3d ApfPlanner::desired_velocity_of(
    const Target& tg, const Eigen::Vector3d& goal, const Eigen::Vector3d& p,
    const Eigen::Vector3d& slot_integral) const {
  if constexpr (K == Target::Kind::kSlot) {
    // PI attraction to the moving slot, with its velocity fed forward (speed matching)
    Eigen::Vector3d corr =
        p_.slot_gain_per_s * (goal - p) + p_.slot_integral_gain_per_s2 * slot_integral;
    const double n = corr.norm();
    if (n > p_.max_correction_mps) corr *= p_.max_correction_mps / n;
    return tg.vel_mps + corr;
  } else if constexpr (K == Target::Kind::kVelocity) {
    return tg.vel_mps;
  } else if constexpr (K == Target::Kind::kArea) {
    const Eigen::Vector3d d = goal - p;
    const double n = d.norm();
    if (n < 1e-6) return Eigen::Vector3d(tg.speed_mps, 0, 0);
    return tg.speed_mps * d / n;
  } else {
    return orbit_velocity(goal, tg.radius_m, tg.speed_mps, p, p_.loiter_gain, p_.climb_gain_per_s);
  }
}

Eigen::Vector3d ApfPlanner::desired_velocity(const Target& tg, const Eigen::Vector3d& goal,
                                             const Eigen::Vector3d& p,
                                             const Eigen::Vector3d& slot_integral) const {
  return with_kind(tg.kind, [&](auto kind) {
    return desired_velocity_of<decltype(kind)::value>(tg, goal, p, slot_integral);
  });
}

// The attraction of every admissible trend into sc.order (returns how many): the state one tick
// ahead (tick() in its parts: the fan's end directions shared by the speed trends), v_des there
// (kind K; `want`, v_des at the UAV now, is it for a velocity target), attraction_sq, and the
// command-change cost. Per-entry tests (redundant at a bound, a bound met inside the tick,
// reversed from last tick) and end speeds are taken once for the three values of each entry.
template <Target::Kind K>
std::size_t ApfPlanner::attraction_pass(const Observation& obs, Scratch& sc,
                                        const PrimitiveTable& table,
                                        const PrimitiveTable::Phasors& ph,
                                        const Eigen::Vector3d& goal,
                                        const Eigen::Vector3d& integral,
                                        const Eigen::Vector3d& want, bool right,
                                        double reversal_cost) const {
  const Airframe& a = *obs.airframe;
  const KinState& s = *obs.state;
  const Target& tg = obs.target;
  const Trend last = last_[static_cast<std::size_t>(obs.uav)];
  const double inv_v2 = 1.0 / (a.speed_max_mps * a.speed_max_mps);
  PrimitiveTable::TickFan& fan = sc.fan;
  table.tick_fan(ph, fan);
  // v_des does not depend on p1 for a velocity target: its part of attraction_sq once
  DesiredPart fixed{Eigen::Vector3d::Zero(), 0, 0};
  if constexpr (K == Target::Kind::kVelocity) fixed = desired_part(want);
  // each entry's values in all_trends() order (0, +1, -1): a trend is redundant when one of its
  // entries is (trend_is_redundant), and its reversal cost is the sum of its entries'
  constexpr std::int8_t kValue[3] = {0, 1, -1};
  bool red_l[3], red_p[3], bound_l[3], bound_p[3];
  double flip_l[3], flip_p[3], flip_y[3], speed_l[3];
  for (int i = 0; i < 3; ++i) {
    const Trend fl{kValue[i], 0, 0}, fp{0, kValue[i], 0};
    red_l[i] = trend_is_redundant(a, s, fl);
    red_p[i] = trend_is_redundant(a, s, fp);
    bound_l[i] = table.tick_meets_bound(s, fl);
    bound_p[i] = table.tick_meets_bound(s, fp);
    speed_l[i] = table.tick_end_speed(s, fl);
    flip_l[i] = kValue[i] * last.f_l < 0;
    flip_p[i] = kValue[i] * last.f_pitch < 0;
    flip_y[i] = kValue[i] * last.f_yaw < 0;
  }
  const auto& trends = all_trends();
  // every trend's state one tick ahead, as rows of 27 (TrendRows: f_l's nine (f_pitch, f_yaw)
  // from 9 * il, by fan index): the closed positions and the fan's directions at the end speed,
  // each f_l's written whole with its padding, which the next one's overwrites; where a bound is
  // met inside the tick the model's own step instead. Then their attractions, four at a time.
  // (A redundant f_l is laid out too, never read: every lane holds a value.)
  TrendRows p1, v1, level;  // level: v1's level horizontal velocity (attraction.h), x and y
  std::array<double, TrendRows::kSize> att;
  for (int il = 0; il < 3; ++il) {
    const auto at = static_cast<std::size_t>(9 * il);
    table.closed_tick_positions(s, ph, kValue[il], p1, at);
    fan_velocities(fan, speed_l[il], v1, level, at);
  }
  for (int il = 0; il < 3; ++il) {
    if (red_l[il]) continue;
    for (int ip = 0; ip < 3; ++ip) {
      if (red_p[ip] || !(bound_l[il] || bound_p[ip])) continue;
      for (int iy = 0; iy < 3; ++iy) {
        const Trend& f = trends[static_cast<std::size_t>(il * 9 + ip * 3 + iy)];
        const auto k = static_cast<std::size_t>(9 * il + PrimitiveTable::fan_index(f));
        Eigen::Vector3d vel;
        const KinState end = table.tick(s, ph, f, &vel);
        p1.set(k, end.pos_m);
        v1.set(k, vel);
        const std::complex<double> head = unit_phasor(end.yaw_rad);
        level.x[k] = end.speed_mps * head.real();
        level.y[k] = end.speed_mps * head.imag();
      }
    }
  }
  attractions<K>(tg, goal, integral, fixed, p1, v1, level, att);
  // the admissible trends in all_trends() order, with the command-change cost, which belongs to
  // the part known before the primitive (a lower bound): reversal_cost per reversed entry
  std::size_t m = 0;
  for (int il = 0; il < 3; ++il) {
    if (red_l[il]) continue;
    for (int ip = 0; ip < 3; ++ip) {
      if (red_p[ip]) continue;
      for (int iy = 0; iy < 3; ++iy) {
        const int t = il * 9 + ip * 3 + iy;
        const auto fi = static_cast<std::size_t>(PrimitiveTable::fan_index(trends[static_cast<std::size_t>(t)]));
        const double flips = flip_l[il] + flip_p[ip] + flip_y[iy];
        sc.order[m] = {att[9 * static_cast<std::size_t>(il) + fi] * inv_v2 + flips * reversal_cost,
                       tie_rank(t, right)};
        if (m == 0 || ranks_before(sc.order[m], sc.order[sc.order_min])) sc.order_min = m;
        ++m;
      }
    }
  }
  return m;
}

// attraction_sq of each trend's v1 (its level horizontal velocity in `level`) against v_des at
// its p1 (kind K; `fixed` for a velocity target), for the 27 entries of the rows, four at a time
// in AVX lanes, two in SSE2 ones, where they are there: each lane the scalar's bits
template <Target::Kind K>
void ApfPlanner::attractions(const Target& tg, const Eigen::Vector3d& goal,
                             const Eigen::Vector3d& integral, const DesiredPart& fixed,
                             const TrendRows& p1, const TrendRows& v1, const TrendRows& level,
                             std::array<double, TrendRows::kSize>& att) const {
  auto scalar = [&](std::size_t k) {
    const double hx = level.x[k], hy = level.y[k];
    if constexpr (K == Target::Kind::kVelocity)
      att[k] = attraction_sq(v1.at(k), hx, hy, fixed);
    else if constexpr (K == Target::Kind::kArea)
      att[k] = attraction::area_attraction_sq(v1.at(k), hx, hy, goal - p1.at(k), tg.speed_mps);
    else
      att[k] = attraction_sq(v1.at(k), hx, hy,
                             desired_part(desired_velocity_of<K>(tg, goal, p1.at(k), integral)));
  };
  constexpr std::size_t kTrends = 27;
#if defined(__SSE2__)
  using L = lanes::WideLanes;
  using V = lanes::VectorOf<L>;
  constexpr std::size_t W = sizeof(V) / sizeof(double);
  static_assert(TrendRows::kSize >= (kTrends + W - 1) / W * W);
  auto row = [](const TrendRows& r, std::size_t k) {
    return L{lanes::vload<V>(r.x + k), lanes::vload<V>(r.y + k), lanes::vload<V>(r.z + k)};
  };
  for (std::size_t k = 0; k < kTrends; k += W) {
    const L w = row(v1, k);
    const V hx = lanes::vload<V>(level.x + k), hy = lanes::vload<V>(level.y + k);
    L vd;
    V hd, nd, out;
    bool ok = true;
    if constexpr (K == Target::Kind::kVelocity) {
      vd = lanes::broadcast<L>(fixed.vd);
      hd = lanes::splat<V>(fixed.hd);
      nd = lanes::splat<V>(fixed.nd);
      ok = attraction::attraction_sq_lanes(w, hx, hy, vd, hd, nd, &out);
    } else if constexpr (K == Target::Kind::kArea) {
      // desired_velocity_of<kArea>: the cruise speed towards the goal from p1
      ok = attraction::area_attraction_sq_lanes(w, hx, hy, lanes::broadcast<L>(goal) - row(p1, k),
                                                tg.speed_mps, &out);
    } else if constexpr (K == Target::Kind::kLoiter) {
      // desired_velocity_of<kLoiter>: the orbit's velocity field at each lane's p1
      ok = orbit_velocity_lanes(goal, tg.radius_m, tg.speed_mps, row(p1, k), p_.loiter_gain,
                                p_.climb_gain_per_s, &vd) &&
           attraction::desired_part_lanes(vd, &hd, &nd) &&
           attraction::attraction_sq_lanes(w, hx, hy, vd, hd, nd, &out);
    } else {
      // desired_velocity_of<kSlot>: the slot's velocity plus the capped PI correction from p1
      const L corr = lanes::splat<V>(p_.slot_gain_per_s) * (lanes::broadcast<L>(goal) - row(p1, k)) +
                     lanes::splat<V>(p_.slot_integral_gain_per_s2) * lanes::broadcast<L>(integral);
      const V n = lanes::norm(corr), cap = lanes::splat<V>(p_.max_correction_mps);
      const V over = lanes::vgt(n, cap), scale = lanes::vdiv(cap, n);
      const L capped{lanes::blend(over, lanes::vmul(corr.x, scale), corr.x),
                     lanes::blend(over, lanes::vmul(corr.y, scale), corr.y),
                     lanes::blend(over, lanes::vmul(corr.z, scale), corr.z)};
      vd = lanes::broadcast<L>(tg.vel_mps) + capped;
      ok = attraction::desired_part_lanes(vd, &hd, &nd) &&
           attraction::attraction_sq_lanes(w, hx, hy, vd, hd, nd, &out);
    }
    if (ok) {
      lanes::vstore(att.data() + k, out);
    } else {  // a lane the lanes do not take (the scalar's special cases): all of them scalar
      for (std::size_t i = 0; i < W && k + i < kTrends; ++i) scalar(k + i);
    }
  }
#else
  for (std::size_t k = 0; k < kTrends; ++k) scalar(k);
#endif
}

double ApfPlanner::barrier(double d, double d_contact, double margin) const {
  const double d_safe = d_contact + margin;
  if (d >= d_safe) return 0.0;
  const double x = (d_safe - d) / margin;
  double c = p_.repulsion_weight * x * x;
  if (d < d_contact) c += p_.collision_weight * (1.0 + (d_contact - d) / std::max(d_contact, 1.0));
  return c;
}

// its three parts in a fixed order, each adding to c; the first two stop early (true) once
// attraction + c exceeds beat. Never inlined (clang would): tools/count splits a candidate's
// cost at its boundary
[[gnu::noinline]] double ApfPlanner::repulsion(const Observation& obs, const Scratch& sc,
                                               const Prediction& cand, const EndVelocity& end,
                                               double attraction, double beat) const {
  double c = 0.0;
  if (teammate_repulsion(obs, sc, cand, attraction, beat, c)) return c;
  if (obstacle_repulsion(obs, sc, cand, attraction, beat, c)) return c;
  terrain_repulsion(obs, sc, cand, end, c);
  return c;
}

// the rows hold every sample a prediction can have
static_assert(kPathRowSamples >= static_cast<std::size_t>(PredictionGrid::kMaxSamples));

// teammates it must avoid: the barrier at the nearest approach of the two paths (in squares: one
// root per teammate, and only when the barrier needs the distance), and a stranger's sense cost
bool ApfPlanner::teammate_repulsion(const Observation& obs, const Scratch& sc,
                                    const Prediction& cand, double attraction, double beat,
                                    double& c) const {
  if (sc.neighbours.empty()) return false;
  const double ri = obs.airframe->collision_radius_m;
  std::array<double, 3 * kPathRow> rows;  // the candidate's path as path_approach_sq reads it
  path_rows(cand.pos_m.data(), cand.n, rows.data());
  // Every point of either path, between the samples too, lies in the box around its samples: a
  // neighbour whose box lies beyond the barrier from the candidate's cannot come inside it and
  // adds exactly nothing: the box test first, for a block of neighbours at a time
  const PathBounds box = bounds_of(cand);
  auto box_near = [&](std::size_t nb) {
    const PathBounds& nbox = sc.neighbour_box[nb];
    const double g2 = (nbox.lo - box.hi).cwiseMax(box.lo - nbox.hi).cwiseMax(0.0).squaredNorm();
    return !(g2 > sc.neighbour_reach_sq[nb]);
  };
  return kept_in_blocks(sc.neighbours.size(), box_near, [&](std::size_t nb) {
    const Teammate& tm = obs.teammates[static_cast<std::size_t>(sc.neighbours[nb])];
    const double contact = ri + tm.airframe->collision_radius_m, margin = sc.neighbour_margin[nb];
    const double safe = contact + margin;
    const int n = tm.path ? std::min(cand.n, tm.path.n) : cand.n;
    const double d2 = path_approach_sq(rows.data(), &sc.neighbour_rows[nb * 3 * kPathRow], n);
    if (d2 >= safe * safe) return false;  // barrier() is exactly 0 there
    c += barrier(std::sqrt(d2), contact, margin);
    if (tm.stranger && p_.stranger_sense_cost > 0 && obs.model == ModelKind::kPaper) {
      // the one above climbs, the one below descends (both see the same sign of dz, so the
      // senses are complementary); level pairs by index, the lower climbing
      const double dz = obs.state->pos_m.z() - tm.state->pos_m.z();
      const int pitch_sense = dz > 0 ? 1 : (dz < 0 ? -1 : (obs.uav < tm.index ? 1 : -1));
      const double dp = (sc.cand_f.f_pitch - pitch_sense) / 2.0,
                   dy = (sc.cand_f.f_yaw - sc.neighbour_yaw_sense[nb]) / 2.0;
      c += p_.stranger_sense_cost * (dp * dp + dy * dy);
    }
    return attraction + c > beat;
  });
}

// static obstacles: the barrier at the sample nearest each
bool ApfPlanner::obstacle_repulsion(const Observation& obs, const Scratch& sc,
                                    const Prediction& cand, double attraction, double beat,
                                    double& c) const {
  const double ri = obs.airframe->collision_radius_m;
  for (int o : sc.obstacles) {
    double dmin = std::numeric_limits<double>::infinity();
    for (int k = 1; k <= cand.n; ++k)
      dmin = std::min(dmin, signed_distance(obs.obstacles[static_cast<std::size_t>(o)], cand.pos_m[k]));
    c += barrier(dmin, ri, p_.obstacle_margin_m);
    if (attraction + c > beat) return true;
  }
  return false;
}

// terrain below the primitive, then straight on (or along the target's path) for the terrain
// look-ahead: the barrier at the lowest height above ground
void ApfPlanner::terrain_repulsion(const Observation& obs, const Scratch& sc,
                                   const Prediction& cand, const EndVelocity& end,
                                   double& c) const {
  if (!obs.world) return;
  const double ri = obs.airframe->collision_radius_m;
  const double ceiling = obs.world->terrain_max_z() + p_.terrain_clearance_m + ri;
  const double margin = std::max(p_.terrain_clearance_m - ri, 1.0);
  double agl_min = std::numeric_limits<double>::infinity();
  const int extra = sc.terrain_ahead_clear ? 0 : n_terrain_;
  const bool along = !sc.target_ahead.empty();
  // Straight on, the look-ahead's heights are linear in k (and rounding is monotone), so its
  // lowest is at one of its two ends: when those and every primitive sample are above the
  // ceiling, the loop below would skip every sample, and it is skipped whole (without taking
  // the end velocity's heading)
  if (!along) {
    double zlo = std::numeric_limits<double>::infinity();
    for (int k = 1; k <= cand.n; ++k) zlo = std::min(zlo, cand.pos_m[k].z());
    if (extra > 0) {
      const double vz = end.z(), z_end = cand.pos_m[cand.n].z();
      zlo = std::min(
          {zlo, z_end + vz * (1 * p_.sample_dt_s), z_end + vz * (extra * p_.sample_dt_s)});
    }
    if (zlo > ceiling) return;
  }
  const Eigen::Vector3d end_vel = along || extra == 0 ? Eigen::Vector3d::Zero() : end.vec();
  for (int k = 1; k <= cand.n + extra; ++k) {
    const Eigen::Vector3d q =
        k <= cand.n ? cand.pos_m[k]
        : along     ? Eigen::Vector3d(cand.pos_m[cand.n] + sc.target_ahead[static_cast<std::size_t>(k)] -
                                      sc.target_ahead[static_cast<std::size_t>(cand.n)])
                    : Eigen::Vector3d(cand.pos_m[cand.n] + end_vel * ((k - cand.n) * p_.sample_dt_s));
    if (q.z() > ceiling) continue;
    const double h = obs.world->terrain_height_below(q, std::numeric_limits<double>::infinity());
    if (std::isfinite(h)) agl_min = std::min(agl_min, q.z() - h);  // else no terrain there
  }
  if (std::isfinite(agl_min)) c += barrier(agl_min, ri, margin);
}

// The turn (f_yaw) that widens a stranger's miss: away from the side it passes on when both fly
// straight on, at the nearest approach of the two level lines (now, if they are not closing).
// Turning right moves this UAV's velocity to its right, so the miss grows when the stranger
// passes on its left, and shrinks (a crossing) when it passes on its right. The stranger sees the
// same miss from the other side (every difference below changes sign exactly), so its sense
// widens the miss too. A miss within a tenth of the contact distance has no side worth keeping
// (a meeting dead ahead, or many at one point, as on the antipodal circle, where the side would
// be rounding's): then both turn right, as a head-on pair does, and a crowd circles one way.
int ApfPlanner::stranger_yaw_sense(const Eigen::Vector3d& p_i, const Eigen::Vector3d& v_i,
                                   const Eigen::Vector3d& p_j, const Eigen::Vector3d& v_j,
                                   double contact_m) {
  const double rx = p_j.x() - p_i.x(), ry = p_j.y() - p_i.y();
  const double wx = v_j.x() - v_i.x(), wy = v_j.y() - v_i.y();
  const double w2 = wx * wx + wy * wy, closing = -(rx * wx + ry * wy);
  const double t = w2 > 0 && closing > 0 ? closing / w2 : 0.0;
  const double mx = rx + wx * t, my = ry + wy * t;  // the miss: the stranger from here
  const double no_side = 0.1 * contact_m;
  if (mx * mx + my * my <= no_side * no_side) return -1;
  const double side = v_i.x() * my - v_i.y() * mx;  // > 0: it passes on this UAV's left
  return side < 0 ? 1 : -1;
}

// The teammate barrier widens with the pair's relative speed: a teammate closing fast is given
// room early, one flying alongside (formation flight) only the fixed margin. A teammate whose
// primitive cannot come inside the barrier within the horizon, however the two fly, adds exactly
// nothing: dropped. Each moves at most (v + a_up * H) * H from where it is now. Never inlined
// (clang's link-time optimisation would): tools/count reads its cost at its boundary.
[[gnu::noinline]] void ApfPlanner::find_neighbours(const Observation& obs, Scratch& sc) const {
  const Airframe& a = *obs.airframe;
  const KinState& s = *obs.state;
  const int n = n_samples_;
  sc.neighbours.clear();
  sc.neighbour_margin.clear();
  sc.neighbour_yaw_sense.clear();
  sc.neighbour_box.clear();
  sc.neighbour_reach_sq.clear();
  sc.stranger_near = false;
  const Eigen::Vector3d& v_now = sc.v_now;
  const double H = p_.horizon_s;
  const double reach_i = (s.speed_mps + a.accel_up_mps2 * H) * H;
  // the path length L(t_j) = v t + a_up t^2 / 2 at each sample time, the same for every teammate
  std::array<double, PredictionGrid::kMaxSamples + 1> path_len;
  for (int j = 0; j <= n; ++j) {
    const double t = j * p_.sample_dt_s;
    path_len[static_cast<std::size_t>(j)] = s.speed_mps * t + 0.5 * a.accel_up_mps2 * t * t;
  }
  // What both passes below take of a teammate: its reach, the contact distance, its fixed
  // margin, the samples its box covers and how far that box is from here per axis (zero
  // without a path: the box around the teammate's samples holds every segment)
  struct Terms {
    double reach_j, contact, fixed_margin;
    int m;
    Eigen::Vector3d out;
  };
  auto terms_of = [&](const Teammate& tm) {
    const Airframe& aj = *tm.airframe;
    Terms t{(tm.state->speed_mps + aj.accel_up_mps2 * H) * H,
            a.collision_radius_m + aj.collision_radius_m,
            tm.stranger ? p_.stranger_margin_m : p_.separation_margin_m, 0,
            Eigen::Vector3d::Zero()};
    if (const PathView pj = tm.path) {
      t.m = std::min(n, pj.n);
      const PathBounds box = tm.path_bounds && t.m == pj.n ? *tm.path_bounds : bounds_of(pj, t.m);
      t.out = (box.lo - s.pos_m).cwiseMax(s.pos_m - box.hi).cwiseMax(0.0);
    }
    return t;
  };
  // The cheap tests (avoid, the widest barrier, the box) for a block of teammates at a time
  // (half the box tests went the other way from the one before), then the rest for the kept ones
  auto cheap = [&](std::size_t k) {
    const Teammate& tm = obs.teammates[k];
    const KinState& sj = *tm.state;
    const Terms t = terms_of(tm);
    // the closing speed is at most the sum of the speeds: beyond the widest barrier that
    // allows (1 mm spare for rounding) and both reaches, the teammate is dropped before any
    // root is taken
    const double widest_barrier =
        t.contact + t.fixed_margin + p_.closing_margin_s * (s.speed_mps + sj.speed_mps) + 1e-3;
    const double widest = reach_i + t.reach_j + widest_barrier;
    bool keep = tm.avoid & !((s.pos_m - sj.pos_m).squaredNorm() > widest * widest);
    if (tm.path) {
      // the box in squares against the widest barrier (it drops most teammates before a root
      // is taken): beyond it the tests below drop the teammate too
      const double reach_box = path_len[static_cast<std::size_t>(t.m)] + widest_barrier + 1e-3;
      keep = keep & !(t.out.squaredNorm() > reach_box * reach_box);
    }
    return keep;
  };
  kept_in_blocks(obs.teammates.size(), cheap, [&](std::size_t k) {
    const Teammate& tm = obs.teammates[k];
    const KinState& sj = *tm.state;
    const auto [reach_j, contact, fixed_margin, m, out] = terms_of(tm);
    const PathView pj = tm.path;
    const double gap = (s.pos_m - sj.pos_m).norm() - reach_i - reach_j;
    const double margin = fixed_margin + p_.closing_margin_s * (v_now - tm.vel_mps).norm();
    const double safe = contact + margin;
    if (gap > safe) return false;
    // the teammate's path is known: drop it when no candidate could come inside the barrier.
    // Every candidate sample (and the segments between them) lies within the path length
    // L(t) = v t + a_up t^2 / 2 of where this UAV is now, so each segment of the teammate's
    // path is at least (its distance from here) - L(end of segment) from any candidate's
    if (pj) {
      // first the box: beyond reach plus the barrier, with a millimetre to spare for rounding,
      // no bound below can fall inside it, and the teammate is dropped without them (the same
      // decision, cheaper)
      if (out.norm() - path_len[static_cast<std::size_t>(m)] > safe + 1e-3) return false;
      bool near = (s.pos_m - pj.pos_m[0]).norm() < safe;
      int j = 1;
#if defined(__SSE2__)
      const Lanes here = lanes::broadcast<Lanes>(s.pos_m);
      const __m128d safe_l = _mm_set1_pd(safe);
      __m128d any_near = _mm_setzero_pd();
      for (; j + 1 <= m; j += 2) {  // two segments at a time, the scalar's bits (below)
        const auto sj0 = static_cast<std::size_t>(j - 1);
        const __m128d d =
            point_segment_distance2(here, lanes::load(pj.pos_m[sj0], pj.pos_m[sj0 + 1]),
                                    lanes::load(pj.pos_m[sj0 + 1], pj.pos_m[sj0 + 2]));
        const __m128d b =
            _mm_sub_pd(_mm_sub_pd(d, _mm_loadu_pd(&path_len[sj0 + 1])), _mm_set1_pd(1e-6));
        any_near = _mm_or_pd(any_near, _mm_cmplt_pd(b, safe_l));
      }
      near = near || _mm_movemask_pd(any_near) != 0;
#endif
      for (; j <= m; ++j) {
        const double b = point_segment_distance(s.pos_m, pj.pos_m[j - 1], pj.pos_m[j]) -
                         path_len[static_cast<std::size_t>(j)] - 1e-6;
        near = near || b < safe;
      }
      if (!near) return false;
    }
    // its path as path_approach_sq reads it (a teammate without one: where it is, still)
    const std::size_t at = sc.neighbours.size() * 3 * kPathRow;  // grown, never shrunk
    if (sc.neighbour_rows.size() < at + 3 * kPathRow)
      sc.neighbour_rows.resize(std::max(2 * sc.neighbour_rows.size(), at + 3 * kPathRow));
    if (pj) {
      path_rows(pj.pos_m, pj.n, &sc.neighbour_rows[at]);
      sc.neighbour_box.push_back(tm.path_bounds ? *tm.path_bounds : bounds_of(pj));
    } else {
      still_rows(sj.pos_m, &sc.neighbour_rows[at]);
      sc.neighbour_box.push_back(PathBounds{sj.pos_m, sj.pos_m});
    }
    sc.neighbours.push_back(static_cast<int>(k));
    sc.stranger_near = sc.stranger_near || tm.stranger;
    sc.neighbour_margin.push_back(margin);
    sc.neighbour_reach_sq.push_back((safe + 1e-3) * (safe + 1e-3));
    sc.neighbour_yaw_sense.push_back(
        tm.stranger ? stranger_yaw_sense(s.pos_m, v_now, sj.pos_m, tm.vel_mps, contact) : 0);
    return false;
  });
}

// the target's path ahead, for the terrain look-ahead: a slot or the leader's frame. Not filled
// when no look-ahead sample can come below the terrain barrier's ceiling (the samples beyond the
// primitive are then skipped, exactly as repulsion() would skip each): the candidate's end lies
// at most reach_i below the UAV, and the target's path drops at most by its frame's altitude
// range plus the slot's lever arm times the frame's pitch range over the look-ahead.
void ApfPlanner::fill_target_ahead(const Observation& obs, Scratch& sc) const {
  const Target& tg = obs.target;
  sc.target_ahead.clear();
  sc.terrain_ahead_clear = false;
  if (!obs.world || !obs.frame_ahead || obs.frame_ahead->n <= 0 || n_terrain_ <= 0 ||
      (tg.kind != Target::Kind::kSlot && tg.kind != Target::Kind::kVelocity))
    return;
  const FrameAhead& fa = *obs.frame_ahead;
  const KinState& s = *obs.state;
  const int total = n_samples_ + n_terrain_;
  {
    const int last =
        std::min(fa.n - 1, static_cast<int>(std::ceil(total * p_.sample_dt_s / fa.dt_s)) + 1);
    double zlo = kBig, zhi = -kBig, plo = kBig, phi = -kBig;
    for (int k = 0; k <= last; ++k) {
      const FrameAhead::Sample& f = fa.sample[static_cast<std::size_t>(k)];
      zlo = std::min(zlo, f.pos_m.z());
      zhi = std::max(zhi, f.pos_m.z());
      plo = std::min(plo, f.pitch_rad);
      phi = std::max(phi, f.pitch_rad);
    }
    const double arm = tg.kind == Target::Kind::kSlot
                           ? hypot_fast(tg.slot_body_m.x(), tg.slot_body_m.z())
                           : 0.0;
    const double H = p_.horizon_s;
    const double reach_i = (s.speed_mps + obs.airframe->accel_up_mps2 * H) * H;
    const double ceiling =
        obs.world->terrain_max_z() + p_.terrain_clearance_m + obs.airframe->collision_radius_m;
    if (s.pos_m.z() - reach_i - (zhi - zlo) - arm * (phi - plo) > ceiling + 1.0) {
      sc.terrain_ahead_clear = true;
      return;
    }
  }
  for (int k = 0; k <= total; ++k) {
    const KinState f = fa.at(k * p_.sample_dt_s, s.speed_mps);
    sc.target_ahead.push_back(tg.kind == Target::Kind::kSlot ? slot_to_world(f, tg.slot_body_m)
                                                             : f.pos_m);
  }
}

// static obstacles within reach this horizon, in index order
void ApfPlanner::find_obstacles(const Observation& obs, Scratch& sc) const {
  sc.obstacles.clear();
  if (!obs.world || obs.obstacles.empty()) return;
  const KinState& s = *obs.state;
  const double reach = interaction_radius_m(s, *obs.airframe);
  const Eigen::Vector3d lo = s.pos_m.array() - reach, hi = s.pos_m.array() + reach;
  obs.world->obstacles_in_box(lo, hi, sc.obstacles);
  std::sort(sc.obstacles.begin(), sc.obstacles.end());
}

// the integral of a wingman's slot error at t (reset away from the slot: no wind-up)
void ApfPlanner::update_integral(const Observation& obs, Eigen::Vector3d& integral) const {
  const Target& tg = obs.target;
  const Eigen::Vector3d err_now =
      tg.pos_m + tg.vel_mps * (obs.t_s - obs.target_time_s) - obs.state->pos_m;
  if (tg.kind == Target::Kind::kSlot && err_now.norm() < p_.slot_integral_zone_m) {
    integral += err_now * obs.dt_s;
    const double cap = p_.slot_integral_max_mps / p_.slot_integral_gain_per_s2;
    const double nI = integral.norm();
    if (nI > cap) integral *= cap / nI;
  } else {
    integral.setZero();
  }
}

Decision ApfPlanner::decide(const Observation& obs) {
  Scratch& sc = scratch_[static_cast<std::size_t>(obs.worker)];
  Eigen::Vector3d& integral = slot_integral_[static_cast<std::size_t>(obs.uav)];
  const Target& tg = obs.target;
  const Eigen::Vector3d goal = tg.pos_m + tg.vel_mps * (obs.t_s + obs.dt_s - obs.target_time_s);
  const KinState& s = *obs.state;
  // the simulator's (the same arithmetic), else taken here (a controller's test rig)
  sc.v_now = obs.attitude ? obs.vel_mps : Eigen::Vector3d(s.speed_mps * heading_vector(s.pitch_rad, s.yaw_rad));
  find_neighbours(obs, sc);
  fill_target_ahead(obs, sc);
  find_obstacles(obs, sc);
  update_integral(obs, integral);
  return obs.model == ModelKind::kPaper ? decide_trend(obs, sc, goal, integral)
                                        : decide_velocity(obs, sc, goal, integral);
}

// the start of either search: no command chosen yet (cost +infinity) and the candidate path
// starting where the UAV is, one sample per p_.samples()
Decision ApfPlanner::no_decision(Scratch& sc, const KinState& s) const {
  Decision best;
  best.cost = std::numeric_limits<double>::infinity();
  best.has_path = true;
  sc.cand.n = n_samples_;
  sc.cand.pos_m[0] = s.pos_m;
  return best;
}

// The paper's model: every admissible trend's attraction needs only the state one tick ahead
// (cheap, from the shared phasors); repulsion only adds, so primitives are predicted in order of
// attraction and the search stops once the attraction alone exceeds the best total. The winner
// is the lowest total, ties to the first trend in all_trends() order, as an exhaustive search.
Decision ApfPlanner::decide_trend(const Observation& obs, Scratch& sc, const Eigen::Vector3d& goal,
                                  const Eigen::Vector3d& integral) {
  const KinState& s = *obs.state;
  const Target& tg = obs.target;
  const int n = n_samples_;
  Decision best = no_decision(sc, s);
  Prediction& cand = sc.cand;
  const PrimitiveTable& table = tables_[static_cast<std::size_t>(table_of_[static_cast<std::size_t>(obs.uav)])];
  const PrimitiveTable::Phasors ph =
      obs.attitude ? *obs.attitude : PrimitiveTable::phasors(s.pitch_rad, s.yaw_rad);
  const auto& trends = all_trends();
  Trend& last = last_[static_cast<std::size_t>(obs.uav)];
  // Ties are read with yaw turned towards the side the UAV wants to go (tie_rank): a mirror
  // image of the situation then breaks its ties the mirror way, so a mirror-symmetric scene
  // stays symmetric (Figure 4 under mutual avoidance).
  const Eigen::Vector3d& v_now = sc.v_now;
  const Eigen::Vector3d want = desired_velocity(tg, goal, s.pos_m, integral);
  const double side_z = v_now.x() * want.y() - v_now.y() * want.x();
  const bool right = side_z < 0;
  // a stranger in conflict (among the neighbours: it can come inside the barrier) makes a
  // reversal dear (ApfParams::stranger_reversal_cost)
  const double reversal_cost = sc.stranger_near ? p_.stranger_reversal_cost : p_.reversal_cost;
  std::size_t m = with_kind(tg.kind, [&](auto kind) {
    return attraction_pass<decltype(kind)::value>(obs, sc, table, ph, goal, integral, want,
                                                  right, reversal_cost);
  });
  // candidates in ascending (attraction, tie rank) order, as a sort would give them, but each
  // selected only when the search gets to it (it usually stops after a few of the 27)
  int best_r = -1;
  for (std::size_t k = 0; k < m; ++k) {
    std::size_t lo = k == 0 ? sc.order_min : k;  // the first: found by the attraction pass
    for (std::size_t j = k + 1; k > 0 && j < m; ++j)
      if (ranks_before(sc.order[j], sc.order[lo])) lo = j;
    std::swap(sc.order[k], sc.order[lo]);
    const auto [attraction, r] = sc.order[k];
    const double tie = tie_width(best.cost);
    if (attraction > best.cost + tie) break;
    if (attraction >= best.cost - tie && r > best_r) continue;
    const int t = tie_rank(r, right);  // the mirror is its own inverse
    double end_pitch = 0, end_yaw = 0;
    sc.cand_f = trends[static_cast<std::size_t>(t)];
    table.samples(s, ph, sc.cand_f, n, cand.pos_m.data(), &end_pitch, &end_yaw);
    const double rep = repulsion(obs, sc, cand, EndVelocity{s.speed_mps, end_pitch, end_yaw, nullptr},
                                 attraction, best.cost + tie);
    const double c = attraction + rep;
    if (c < best.cost - tie || (c <= best.cost + tie && r < best_r)) {
      best.cost = c;
      best.avoiding = rep > 0;
      // barrier() adds collision_weight for a predicted contact, and nothing else comes near it
      best.no_way_out = rep >= p_.collision_weight;
      best_r = r;
      best.command.f = trends[static_cast<std::size_t>(t)];
      copy_samples(cand, best.path);
    }
    // after the first candidate the best total is finite: only entries at or below it can be
    // visited (the loop breaks at the first above, and the total only falls), so the others are
    // dropped before the next selections scan them (k = 0 always gets here: the total was +inf)
    if (k == 0) {
      std::size_t kept = 1;
      const double tie0 = tie_width(best.cost);
      for (std::size_t j = 1; j < m; ++j)
        if (sc.order[j].first <= best.cost + tie0) sc.order[kept++] = sc.order[j];
      m = kept;
    }
  }
  last = best.command.f;
  return best;
}

// the point-mass model: velocity commands around the desired one, all at its (clamped) speed
Decision ApfPlanner::decide_velocity(const Observation& obs, Scratch& sc,
                                     const Eigen::Vector3d& goal,
                                     const Eigen::Vector3d& integral) const {
  const Airframe& a = *obs.airframe;
  const KinState& s = *obs.state;
  const int n = n_samples_;
  Decision best = no_decision(sc, s);
  Prediction& cand = sc.cand;
  const double inv_v2 = 1.0 / (a.speed_max_mps * a.speed_max_mps);
  const Eigen::Vector3d vd = desired_velocity(obs.target, goal, s.pos_m, integral);
  const Eigen::Vector3d vd_c = clamp_velocity(a, s, vd);
  const double speed = vd_c.norm();
  for (const Trend& f : all_trends()) {
    Eigen::Vector3d v = vd_c;
    if (!(f == Trend{})) {
      const Eigen::Vector3d dir(f.f_l, f.f_pitch, f.f_yaw);
      v = speed * dir.normalized();
    }
    for (int k = 1; k <= n; ++k) cand.pos_m[k] = s.pos_m + v * (k * p_.sample_dt_s);
    double c = (v - vd).squaredNorm() * inv_v2;
    if (c >= best.cost) continue;
    const Eigen::Vector3d end_vel = s.speed_mps * v.normalized();
    const double rep = repulsion(obs, sc, cand, EndVelocity{0, 0, 0, &end_vel}, c, best.cost);
    c += rep;
    if (c < best.cost) {
      best.cost = c;
      best.avoiding = rep > 0;
      best.command.vel_mps = v;
      copy_samples(cand, best.path);
    }
  }
  return best;
}

}  // namespace uavsim
