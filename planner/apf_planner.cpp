#include "planner/apf_planner.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "models/pointmass.h"

namespace uavsim {

const char* model_name(ModelKind m) { return m == ModelKind::kPaper ? "paper" : "pointmass"; }

bool parse_model(const std::string& s, ModelKind* out) {
  if (s == "paper")
    *out = ModelKind::kPaper;
  else if (s == "pointmass")
    *out = ModelKind::kPointMass;
  else
    return false;
  return true;
}

int PlannerParams::samples() const {
  return std::clamp(static_cast<int>(std::lround(horizon_s / sample_dt_s)), 1, kMaxSamples);
}

int PlannerParams::terrain_samples() const {
  return std::max(0, static_cast<int>(std::lround(terrain_lookahead_s / sample_dt_s)) - samples());
}

std::string PlannerParams::validate() const {
  const struct {
    const char* name;
    double v;
  } positive[] = {{"horizon_s", horizon_s},
                  {"sample_dt_s", sample_dt_s},
                  {"slot_gain_per_s", slot_gain_per_s},
                  {"max_correction_mps", max_correction_mps},
                  {"separation_margin_m", separation_margin_m},
                  {"obstacle_margin_m", obstacle_margin_m},
                  {"terrain_clearance_m", terrain_clearance_m},
                  {"repulsion_weight", repulsion_weight},
                  {"collision_weight", collision_weight},
                  {"slot_integral_gain_per_s2", slot_integral_gain_per_s2},
                  {"slot_integral_zone_m", slot_integral_zone_m},
                  {"slot_integral_max_mps", slot_integral_max_mps},
                  {"loiter_gain", loiter_gain},
                  {"climb_gain_per_s", climb_gain_per_s}};
  for (const auto& f : positive)
    if (!std::isfinite(f.v) || f.v <= 0)
      return std::string(f.name) + ": must be a finite number > 0";
  const struct {
    const char* name;
    double v;
  } non_negative[] = {{"terrain_lookahead_s", terrain_lookahead_s},
                      {"closing_margin_s", closing_margin_s}};
  for (const auto& f : non_negative)
    if (!std::isfinite(f.v) || f.v < 0)
      return std::string(f.name) + ": must be a finite number >= 0";
  if (horizon_s / sample_dt_s > kMaxSamples + 0.5)
    return "horizon_s: at most " + std::to_string(kMaxSamples) +
           " samples (horizon_s / sample_dt_s)";
  if (horizon_s < sample_dt_s) return "horizon_s: must be >= sample_dt_s";
  if (terrain_lookahead_s / sample_dt_s > 4 * kMaxSamples)
    return "terrain_lookahead_s: at most " + std::to_string(4 * kMaxSamples) + " samples";
  return {};
}

ApfPlanner::ApfPlanner(const PlannerParams& p) : p_(p) {
  neighbours_.reserve(256);
  neighbour_margin_.reserve(256);
  obstacles_.reserve(64);
}

Eigen::Vector3d ApfPlanner::desired_velocity(const Target& tg, const Eigen::Vector3d& goal,
                                             const Eigen::Vector3d& p,
                                             const PlannerMemory& mem) const {
  switch (tg.kind) {
    case Target::Kind::kSlot: {
      // PI attraction to the moving slot, with its velocity fed forward (speed matching)
      Eigen::Vector3d corr = p_.slot_gain_per_s * (goal - p) +
                             p_.slot_integral_gain_per_s2 * mem.slot_error_integral_ms;
      const double n = corr.norm();
      if (n > p_.max_correction_mps) corr *= p_.max_correction_mps / n;
      return tg.vel_mps + corr;
    }
    case Target::Kind::kVelocity:
      return tg.vel_mps;
    case Target::Kind::kArea: {
      const Eigen::Vector3d d = goal - p;
      const double n = d.norm();
      if (n < 1e-6) return Eigen::Vector3d(tg.speed_mps, 0, 0);
      return tg.speed_mps * d / n;
    }
    case Target::Kind::kLoiter:
      return orbit_velocity(goal, tg.radius_m, tg.speed_mps, p, p_.loiter_gain,
                            p_.climb_gain_per_s);
  }
  return Eigen::Vector3d::Zero();
}

double ApfPlanner::barrier(double d, double d_contact, double margin) const {
  const double d_safe = d_contact + margin;
  if (d >= d_safe) return 0.0;
  const double x = (d_safe - d) / margin;
  double c = p_.repulsion_weight * x * x;
  if (d < d_contact) c += p_.collision_weight * (1.0 + (d_contact - d) / std::max(d_contact, 1.0));
  return c;
}

double ApfPlanner::repulsion(const PlanContext& ctx, int i, const Prediction& cand,
                             const Eigen::Vector3d& end_vel) const {
  const double ri = ctx.airframes[i].collision_radius_m;
  double c = 0.0;
  // teammates it must avoid: closest approach of the two primitives, segment by segment
  for (std::size_t nb = 0; nb < neighbours_.size(); ++nb) {
    const int j = neighbours_[nb];
    const Prediction& pj = ctx.predictions[j];
    const int n = std::min(cand.n, pj.n);
    double dmin = (cand.pos_m[0] - pj.pos_m[0]).norm();
    for (int k = 1; k <= n; ++k)
      dmin = std::min(
          dmin, closest_approach(cand.pos_m[k - 1], cand.pos_m[k], pj.pos_m[k - 1], pj.pos_m[k]));
    c += barrier(dmin, ri + ctx.airframes[j].collision_radius_m, neighbour_margin_[nb]);
  }
  // static obstacles
  for (int o : obstacles_) {
    double dmin = std::numeric_limits<double>::infinity();
    for (int k = 1; k <= cand.n; ++k)
      dmin = std::min(dmin, signed_distance(ctx.obstacles[o], cand.pos_m[k]));
    c += barrier(dmin, ri, p_.obstacle_margin_m);
  }
  // terrain below the primitive, then straight on for the terrain look-ahead
  if (ctx.world) {
    const double ceiling = ctx.world->terrain_max_z() + p_.terrain_clearance_m + ri;
    const double margin = std::max(p_.terrain_clearance_m - ri, 1.0);
    double agl_min = std::numeric_limits<double>::infinity();
    const int extra = p_.terrain_samples();
    for (int k = 1; k <= cand.n + extra; ++k) {
      const Eigen::Vector3d q =
          k <= cand.n
              ? cand.pos_m[k]
              : Eigen::Vector3d(cand.pos_m[cand.n] + end_vel * ((k - cand.n) * p_.sample_dt_s));
      if (q.z() > ceiling) continue;
      const double h = ctx.world->terrain_height_below(q, std::numeric_limits<double>::infinity());
      if (std::isfinite(h)) agl_min = std::min(agl_min, q.z() - h);  // else no terrain there
    }
    if (std::isfinite(agl_min)) c += barrier(agl_min, ri, margin);
  }
  return c;
}

Decision ApfPlanner::plan(const PlanContext& ctx, int i, const Target& tg, double target_time_s,
                          PlannerMemory& mem, Prediction* pred_out) {
  const Airframe& a = ctx.airframes[i];
  const KinState& s = ctx.states[i];
  const int n = p_.samples();
  const double dt = ctx.dt_s;
  const Eigen::Vector3d goal = tg.pos_m + tg.vel_mps * (ctx.t_s + dt - target_time_s);

  // what it must avoid near its reach over the horizon (barrier margins included): one
  // broadphase query each
  const double closing_max = a.speed_max_mps + ctx.max_speed_mps;
  const double reach =
      p_.horizon_s * closing_max + a.collision_radius_m + ctx.max_radius_m +
      std::max(p_.separation_margin_m + p_.closing_margin_s * closing_max, p_.obstacle_margin_m);
  const Eigen::Vector3d lo = s.pos_m.array() - reach, hi = s.pos_m.array() + reach;
  neighbours_.clear();
  if (ctx.avoidance != Avoidance::kNone && ctx.world) {
    ctx.world->uavs_in_box(lo, hi, neighbours_);
    std::erase_if(neighbours_,
                  [&](int j) { return !must_avoid(ctx.avoidance, *ctx.priority, i, j); });
    std::sort(neighbours_.begin(), neighbours_.end());  // fixed summation order
  }
  // The teammate barrier widens with the pair's relative speed: a teammate closing fast is
  // given room early, one flying alongside (formation flight) only the fixed margin.
  // A neighbour whose primitive cannot come inside the barrier within the horizon, however the
  // two fly, adds exactly nothing: drop it. Each moves at most (v + a_up * H) * H from where it
  // is now.
  neighbour_margin_.clear();
  const Eigen::Vector3d v_now = s.speed_mps * heading_vector(s.pitch_rad, s.yaw_rad);
  const double H = p_.horizon_s;
  const double reach_i = (s.speed_mps + a.accel_up_mps2 * H) * H;
  std::size_t kept = 0;
  for (int j : neighbours_) {
    const KinState& sj = ctx.states[j];
    const Airframe& aj = ctx.airframes[j];
    const double closing = (v_now - sj.speed_mps * heading_vector(sj.pitch_rad, sj.yaw_rad)).norm();
    const double margin = p_.separation_margin_m + p_.closing_margin_s * closing;
    const double gap =
        (s.pos_m - sj.pos_m).norm() - reach_i - (sj.speed_mps + aj.accel_up_mps2 * H) * H;
    if (gap > a.collision_radius_m + aj.collision_radius_m + margin) continue;
    neighbours_[kept++] = j;
    neighbour_margin_.push_back(margin);
  }
  neighbours_.resize(kept);
  obstacles_.clear();
  if (ctx.world && !ctx.obstacles.empty()) {
    ctx.world->obstacles_in_box(lo, hi, obstacles_);
    std::sort(obstacles_.begin(), obstacles_.end());
  }

  Decision best;
  best.cost = std::numeric_limits<double>::infinity();
  Prediction cand;
  cand.n = n;
  cand.pos_m[0] = s.pos_m;
  const double inv_v2 = 1.0 / (a.speed_max_mps * a.speed_max_mps);

  // the integral of a wingman's slot error at t (reset away from the slot: no wind-up)
  const Eigen::Vector3d err_now = tg.pos_m + tg.vel_mps * (ctx.t_s - target_time_s) - s.pos_m;
  if (tg.kind == Target::Kind::kSlot && err_now.norm() < p_.slot_integral_zone_m) {
    mem.slot_error_integral_ms += err_now * dt;
    const double cap = p_.slot_integral_max_mps / p_.slot_integral_gain_per_s2;
    const double nI = mem.slot_error_integral_ms.norm();
    if (nI > cap) mem.slot_error_integral_ms *= cap / nI;
  } else {
    mem.slot_error_integral_ms.setZero();
  }

  if (ctx.model == ModelKind::kPaper) {
    for (const Trend& f : all_trends()) {
      if (trend_is_redundant(a, s, f)) continue;
      const KinState s1 = step(a, s, f, dt);
      const Eigen::Vector3d v1 = s1.speed_mps * heading_vector(s1.pitch_rad, s1.yaw_rad);
      const Eigen::Vector3d vd = desired_velocity(tg, goal, s1.pos_m, mem);
      double c = (v1 - vd).squaredNorm() * inv_v2;
      if (c >= best.cost) continue;  // repulsion only adds: no need to predict this one
      KinState sk = s;
      for (int k = 1; k <= n; ++k) {
        sk = step(a, sk, f, p_.sample_dt_s);
        cand.pos_m[k] = sk.pos_m;
      }
      c += repulsion(ctx, i, cand, s.speed_mps * heading_vector(sk.pitch_rad, sk.yaw_rad));
      if (c < best.cost) {
        best.cost = c;
        best.f = f;
        *pred_out = cand;
      }
    }
    return best;
  }

  // point-mass model: velocity commands around the desired one, all at its (clamped) speed
  const Eigen::Vector3d vd = desired_velocity(tg, goal, s.pos_m, mem);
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
    c += repulsion(ctx, i, cand, s.speed_mps * v.normalized());
    if (c < best.cost) {
      best.cost = c;
      best.vel_cmd_mps = v;
      *pred_out = cand;
    }
  }
  return best;
}

void ApfPlanner::predict_hold(const PlanContext& ctx, int i, Prediction* out) const {
  const Airframe& a = ctx.airframes[i];
  const KinState& s = ctx.states[i];
  out->n = p_.samples();
  out->pos_m[0] = s.pos_m;
  if (ctx.model == ModelKind::kPointMass) {
    const Eigen::Vector3d v = s.speed_mps * heading_vector(s.pitch_rad, s.yaw_rad);
    for (int k = 1; k <= out->n; ++k) out->pos_m[k] = s.pos_m + v * (k * p_.sample_dt_s);
    return;
  }
  auto sgn = [](double x) -> std::int8_t { return x > 0 ? 1 : (x < 0 ? -1 : 0); };
  const Trend f{0, sgn(s.pitch_rate_rps), sgn(s.yaw_rate_rps)};
  KinState sk = s;
  for (int k = 1; k <= out->n; ++k) {
    sk = step(a, sk, f, p_.sample_dt_s);
    out->pos_m[k] = sk.pos_m;
  }
}

}  // namespace uavsim
