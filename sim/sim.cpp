#include "sim/sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "models/pointmass.h"
#include "planner/formation.h"
#include "planner/geometry.h"
#include "sim/recorder.h"

namespace uavsim {

namespace {

bool finite(const KinState& k) {
  return k.pos_m.allFinite() && std::isfinite(k.pitch_rad) && std::isfinite(k.yaw_rad) &&
         std::isfinite(k.speed_mps) && std::isfinite(k.pitch_rate_rps) &&
         std::isfinite(k.yaw_rate_rps);
}

// tolerance on model limits: round-off only
constexpr double kEps = 1e-9;

// t = tick * dt, not accumulated (no drift); for dt = 1/k (0.1, 0.05, ...) as tick / k, which
// gives the double nearest the decimal time (0.1 * 493 is 49.300000000000004, 493 / 10 is 49.3)
double tick_time(std::int64_t tick, double dt) {
  const double k = std::round(1.0 / dt);
  if (k >= 1 && std::abs(1.0 / k - dt) <= 1e-15 * dt) return static_cast<double>(tick) / k;
  return static_cast<double>(tick) * dt;
}

}  // namespace

Simulator::Simulator(const Scene& scene, TickObserver* observer)
    : scene_(scene), observer_(observer), planner_(scene.planner) {
  const std::size_t n = scene.size();
  s_.uav.resize(n);
  for (std::size_t i = 0; i < n; ++i) s_.uav[i] = scene.uavs[i].initial;
  s_.prev = s_.uav;
  s_.mid_m.resize(n);
  s_.cmd.assign(n, Trend{});
  s_.vel_cmd_mps.assign(n, Eigen::Vector3d::Zero());
  s_.cmd_pitch_rate_rps.assign(n, 0.0);
  s_.cmd_yaw_rate_rps.assign(n, 0.0);
  s_.target.assign(n, Target{});
  s_.pred.assign(n, Prediction{});
  s_.memory.assign(n, PlannerMemory{});
  s_.mission.reset(scene.mission, s_.uav);
  s_.terrain_contact.assign(n, 0);
  s_.pairs_in_contact.reserve(16);
  s_.pairs_in_contact_next.reserve(16);
  s_.metrics.per_uav.assign(n, UavMetrics{});
  phase_before_.reserve(n);
  watch_pairs_.reserve(4 * n + 16);

  world_ = std::make_unique<BulletWorld>(scene);
  world_->sync(s_.uav, s_.uav);
  for (const auto& k : s_.uav)  // clearance at the start
    s_.metrics.min_terrain_clearance_m =
        std::min(s_.metrics.min_terrain_clearance_m, world_->height_above_terrain(k.pos_m));

  ctx_.model = scene.model;
  ctx_.avoidance = scene.avoidance;
  ctx_.priority = &scene.priority;
  ctx_.world = world_.get();
  ctx_.dt_s = scene.dt_s;
  ctx_.obstacles = scene.obstacles;
  ctx_.max_speed_mps = 0;
  ctx_.max_radius_m = 0;
  for (const auto& u : scene.uavs) {
    ctx_.max_speed_mps = std::max(ctx_.max_speed_mps, u.airframe.speed_max_mps);
    ctx_.max_radius_m = std::max(ctx_.max_radius_m, u.airframe.collision_radius_m);
  }
  airframes_.reserve(n);
  for (const auto& u : scene.uavs) airframes_.push_back(u.airframe);
  ctx_.airframes = airframes_;
  // every airframe a slot must serve bounds how the formation frame may turn
  limits_ = FormationLimits::from(scene.mission, airframes_);
}

Simulator::~Simulator() = default;

void Simulator::emit(double t_s, std::string type, nlohmann::json data) {
  if (observer_) observer_->on_event(Event{t_s, std::move(type), std::move(data)});
}

void Simulator::report_non_finite(double t_s, std::size_t i, const char* message) {
  ++s_.metrics.numerical_faults;
  emit(t_s, "warning",
       {{"kind", "non_finite_state"}, {"uav", scene_.uavs[i].id}, {"message", message}});
}

// formation manager: events, phases, targets (eq. 7)
void Simulator::stage_targets() {
  const Mission& m = scene_.mission;
  MissionState& ms = s_.mission;
  phase_before_.assign(ms.phase.begin(), ms.phase.end());
  const int formation_before = ms.formation;
  const bool dispersed_before = ms.dispersed, assembled_before = ms.assembled;
  const int wp_before = ms.waypoint;
  update_mission(m, limits_, s_.uav, s_.t_s, scene_.dt_s, ms, s_.target);

  if (ms.waypoint != wp_before && s_.tick > 0)
    emit(s_.t_s, "waypoint", {{"uav", scene_.uavs[0].id}, {"waypoint", wp_before}});
  if (ms.formation != formation_before)
    emit(s_.t_s, "formation_change", {{"formation", m.formations[ms.formation].name}});
  if (ms.dispersed && !dispersed_before) emit(s_.t_s, "disperse", nlohmann::json::object());
  if (ms.assembled && !assembled_before) {
    emit(s_.t_s, "assembled", {{"formation", m.formations[ms.formation].name}});
    if (!s_.metrics.assembly_time_s) s_.metrics.assembly_time_s = s_.t_s;
  }
  for (std::size_t i = 0; i < s_.uav.size(); ++i) {
    if (ms.phase[i] != phase_before_[i] && s_.tick > 0)
      emit(s_.t_s, "phase",
           {{"uav", scene_.uavs[i].id},
            {"from", phase_name(phase_before_[i])},
            {"to", phase_name(ms.phase[i])}});
    if (ms.phase[i] == Phase::kLoiter && phase_before_[i] != Phase::kLoiter) {
      s_.metrics.per_uav[i].arrival_time_s = ms.arrival_time_s[i];
      emit(s_.t_s, "arrival", {{"uav", scene_.uavs[i].id}});
    }
    // formation error: wingmen in formation flight, after assembly
    if (i > 0 && ms.phase[i] == Phase::kFormation) {
      const double e = (s_.uav[i].pos_m - s_.target[i].pos_m).norm();
      s_.metrics.formation_error_sq_sum += e * e;
      ++s_.metrics.formation_error_samples;
      s_.metrics.formation_error_max_m = std::max(s_.metrics.formation_error_max_m, e);
    }
  }
}

// APF planner in priority order
void Simulator::stage_plan() {
  const std::size_t n = s_.uav.size();
  const MissionState& ms = s_.mission;
  ctx_.states = s_.uav;
  ctx_.predictions = s_.pred;
  ctx_.t_s = s_.t_s;
  // mutual avoidance needs a guess for teammates that plan later: their last command held
  if (scene_.avoidance == Avoidance::kMutual)
    for (std::size_t i = 0; i < n; ++i)
      planner_.predict_hold(ctx_, static_cast<int>(i), &s_.pred[i]);

  bool leader_done = false;
  KinState leader_next;
  for (int i : scene_.priority.order) {
    Target tg = s_.target[i];
    double tg_time = s_.t_s;
    // a wingman planned after its leader tracks the slot of the leader's committed next state
    if (tg.kind == Target::Kind::kSlot && leader_done) {
      const auto& slot = scene_.mission.formations[ms.formation].slots_body_m[i - 1];
      tg = slot_target(ms.frame, leader_next.pos_m, leader_next.speed_mps, slot, scene_.dt_s);
      tg_time = s_.t_s + scene_.dt_s;
    }
    const Decision d = planner_.plan(ctx_, i, tg, tg_time, s_.memory[i], &s_.pred[i]);
    const Airframe& a = scene_.uavs[i].airframe;
    s_.cmd[i] = d.f;
    s_.vel_cmd_mps[i] = d.vel_cmd_mps;
    if (scene_.model == ModelKind::kPaper) {
      s_.cmd_pitch_rate_rps[i] = pitch_rate_of(a, d.f);
      s_.cmd_yaw_rate_rps[i] = yaw_rate_of(a, d.f);
    } else {
      const KinState nx = step_pointmass(a, s_.uav[i], d.vel_cmd_mps, scene_.dt_s);
      s_.cmd_pitch_rate_rps[i] = nx.pitch_rate_rps;
      s_.cmd_yaw_rate_rps[i] = nx.yaw_rate_rps;
    }
    if (i == 0) {
      leader_done = true;
      leader_next = scene_.model == ModelKind::kPaper
                        ? uavsim::step(a, s_.uav[0], d.f, scene_.dt_s)
                        : step_pointmass(a, s_.uav[0], d.vel_cmd_mps, scene_.dt_s);
    }
  }
}

void Simulator::stage_record() {
  for (std::size_t i = 0; i < s_.uav.size(); ++i) {
    UavMetrics& u = s_.metrics.per_uav[i];
    u.max_yaw_rate_rps = std::max(u.max_yaw_rate_rps, std::abs(s_.cmd_yaw_rate_rps[i]));
    u.max_pitch_rate_rps = std::max(u.max_pitch_rate_rps, std::abs(s_.cmd_pitch_rate_rps[i]));
    u.max_speed_mps = std::max(u.max_speed_mps, s_.uav[i].speed_mps);
    u.min_speed_mps = std::min(u.min_speed_mps, s_.uav[i].speed_mps);
  }
  if (observer_) observer_->on_tick(scene_, s_);
}

// the model over [t, t + dt]; false on a non-finite state (reported, never recorded)
bool Simulator::stage_integrate() {
  const double dt = scene_.dt_s;
  bool violated = false;
  for (std::size_t i = 0; i < s_.uav.size(); ++i) {
    const Airframe& a = scene_.uavs[i].airframe;
    const KinState& cur = s_.uav[i];
    KinState nx, half;
    if (scene_.model == ModelKind::kPaper) {
      nx = uavsim::step(a, cur, s_.cmd[i], dt);
      half = uavsim::step(a, cur, s_.cmd[i], 0.5 * dt);
    } else {
      nx = step_pointmass(a, cur, s_.vel_cmd_mps[i], dt);
      half = step_pointmass(a, cur, s_.vel_cmd_mps[i], 0.5 * dt);
    }
    if (!finite(nx) || !half.pos_m.allFinite()) {
      report_non_finite(s_.t_s + dt, i, "the model produced a non-finite state; run stopped");
      return false;
    }
    // model limits (Table 1): speed range, rates, pitch limit, acceleration
    const double accel = (nx.speed_mps - cur.speed_mps) / dt;
    violated = violated || nx.speed_mps < a.speed_min_mps - kEps ||
               nx.speed_mps > a.speed_max_mps + kEps ||
               std::abs(s_.cmd_pitch_rate_rps[i]) > a.pitch_rate_max_rps + kEps ||
               std::abs(s_.cmd_yaw_rate_rps[i]) > a.yaw_rate_max_rps + kEps ||
               std::abs(nx.pitch_rad) > a.pitch_limit_rad + kEps ||
               accel > a.accel_up_mps2 + 1e-6 || -accel > a.accel_down_mps2 + 1e-6;
    s_.metrics.per_uav[i].path_length_m +=
        (half.pos_m - cur.pos_m).norm() + (nx.pos_m - half.pos_m).norm();
    s_.prev[i] = cur;
    s_.mid_m[i] = half.pos_m;
    s_.uav[i] = nx;
  }
  if (violated) ++s_.metrics.constraint_violations;
  return true;
}

void Simulator::stage_sync() { world_->sync(s_.prev, s_.uav); }

void Simulator::stage_detect() {
  Metrics& m = s_.metrics;
  // the tick just integrated spans [t0, t0 + dt]; the clock already reads its end
  const double dt = scene_.dt_s, t0 = s_.t_s - dt;
  world_->detect(s_.prev, s_.uav, contacts_);

  // continuous-time separation: closest approach over the tick's two exact half-steps
  world_->pairs_within(scene_.separation_watch_m, watch_pairs_);
  s_.pairs_in_contact_next.clear();
  for (const auto& [i, j] : watch_pairs_) {
    double s1 = 0, s2 = 0;
    const double d1 =
        closest_approach(s_.prev[i].pos_m, s_.mid_m[i], s_.prev[j].pos_m, s_.mid_m[j], &s1);
    const double d2 =
        closest_approach(s_.mid_m[i], s_.uav[i].pos_m, s_.mid_m[j], s_.uav[j].pos_m, &s2);
    const double d = std::min(d1, d2);
    const double when = t0 + dt * (d1 <= d2 ? 0.5 * s1 : 0.5 + 0.5 * s2);
    if (d < m.min_separation_m) {
      m.min_separation_m = d;
      m.min_separation_pair = {i, j};
      m.min_separation_time_s = when;
    }
    m.per_uav[i].min_separation_m = std::min(m.per_uav[i].min_separation_m, d);
    m.per_uav[j].min_separation_m = std::min(m.per_uav[j].min_separation_m, d);
    const double contact =
        scene_.uavs[i].airframe.collision_radius_m + scene_.uavs[j].airframe.collision_radius_m;
    if (d < contact) s_.pairs_in_contact_next.emplace_back(i, j);
  }
  // Bullet's narrowphase pairs at the tick's end (the continuous test already covers them; merged
  // so the two can never disagree)
  for (const auto& p : contacts_.uav_pairs) s_.pairs_in_contact_next.push_back(p);
  std::sort(s_.pairs_in_contact_next.begin(), s_.pairs_in_contact_next.end());
  s_.pairs_in_contact_next.erase(
      std::unique(s_.pairs_in_contact_next.begin(), s_.pairs_in_contact_next.end()),
      s_.pairs_in_contact_next.end());
  for (const auto& p : s_.pairs_in_contact_next) {
    if (!std::binary_search(s_.pairs_in_contact.begin(), s_.pairs_in_contact.end(), p)) {
      ++m.collisions;
      emit(t0 + dt, "collision",
           {{"kind", "uav"},
            {"uavs", {scene_.uavs[p.first].id, scene_.uavs[p.second].id}},
            {"uav_index", {p.first, p.second}},
            {"separation_m", (s_.uav[p.first].pos_m - s_.uav[p.second].pos_m).norm()}});
    }
  }
  // an episode ends when the pair is apart again (the renderer and viewer draw the span)
  for (const auto& p : s_.pairs_in_contact)
    if (!std::binary_search(s_.pairs_in_contact_next.begin(), s_.pairs_in_contact_next.end(), p))
      emit(t0 + dt, "collision_end",
           {{"kind", "uav"},
            {"uavs", {scene_.uavs[p.first].id, scene_.uavs[p.second].id}},
            {"uav_index", {p.first, p.second}}});
  std::swap(s_.pairs_in_contact, s_.pairs_in_contact_next);

  // terrain: Bullet contacts and sweeps
  std::vector<std::uint8_t>& tc = s_.terrain_contact;
  std::size_t k = 0;
  for (std::size_t i = 0; i < tc.size(); ++i) {
    const bool touching =
        k < contacts_.terrain.size() && contacts_.terrain[k] == static_cast<int>(i);
    if (touching) ++k;
    const double agl_m = world_->height_above_terrain(s_.uav[i].pos_m);
    if (touching && !tc[i]) {
      ++m.terrain_collisions;
      emit(t0 + dt, "collision",
           {{"kind", "terrain"}, {"uav", scene_.uavs[i].id}, {"height_above_terrain_m", agl_m}});
    }
    if (!touching && tc[i])
      emit(t0 + dt, "collision_end", {{"kind", "terrain"}, {"uav", scene_.uavs[i].id}});
    tc[i] = touching;
    m.min_terrain_clearance_m = std::min(m.min_terrain_clearance_m, agl_m);
  }
  // static obstacles
  s_.obstacle_contacts_next.assign(contacts_.obstacles.begin(), contacts_.obstacles.end());
  for (const auto& p : s_.obstacle_contacts_next) {
    if (!std::binary_search(s_.obstacle_contacts.begin(), s_.obstacle_contacts.end(), p)) {
      ++m.obstacle_collisions;
      emit(t0 + dt, "collision",
           {{"kind", "obstacle"}, {"uav", scene_.uavs[p.first].id}, {"obstacle", p.second}});
    }
  }
  for (const auto& p : s_.obstacle_contacts)
    if (!std::binary_search(s_.obstacle_contacts_next.begin(), s_.obstacle_contacts_next.end(), p))
      emit(t0 + dt, "collision_end",
           {{"kind", "obstacle"}, {"uav", scene_.uavs[p.first].id}, {"obstacle", p.second}});
  std::swap(s_.obstacle_contacts, s_.obstacle_contacts_next);
}

void Simulator::finish(bool completed, std::string reason) {
  finished_ = true;
  s_.metrics.completed = completed;
  s_.metrics.stop_reason = std::move(reason);
  s_.metrics.ticks = s_.tick;
  s_.metrics.sim_time_s = s_.t_s;
}

bool Simulator::step() {
  if (finished_) return false;
  // a non-finite state is caught the tick it appears (integrate refuses to produce one; this
  // catches one injected from outside) and never reaches the record stage
  for (std::size_t i = 0; i < s_.uav.size(); ++i) {
    if (!finite(s_.uav[i])) {
      report_non_finite(s_.t_s, i, "non-finite state; run stopped");
      finish(false, "non-finite state");
      return false;
    }
  }
  stage_targets();
  stage_plan();
  stage_record();
  if (s_.tick >= scene_.ticks()) {
    finish(true, "");
    return false;
  }
  if (!stage_integrate()) {
    finish(false, "non-finite state");
    return false;
  }
  stage_sync();
  ++s_.tick;
  s_.t_s = tick_time(s_.tick, scene_.dt_s);
  stage_detect();
  return true;
}

const Metrics& Simulator::run(const std::atomic<bool>* stop, const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t total = scene_.ticks();
  const std::int64_t every = std::max<std::int64_t>(1, total / 200);
  while (step()) {
    if (stop && stop->load(std::memory_order_relaxed)) {
      // record the state reached, so nothing computed is lost
      stage_targets();
      stage_plan();
      stage_record();
      finish(false, "interrupted");
      emit(s_.t_s, "warning",
           {{"kind", "interrupted"}, {"message", "run interrupted; outputs hold the ticks done"}});
      break;
    }
    if (progress && s_.tick % every == 0) progress(s_.tick, total);
  }
  if (progress) progress(s_.tick, total);
  s_.metrics.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s_.metrics;
}

Metrics run_headless(const Scene& scene, const std::atomic<bool>* stop) {
  HashObserver h;
  Simulator sim(scene, &h);
  Metrics m = sim.run(stop);
  m.trajectory_hash = h.hash();
  return m;
}

}  // namespace uavsim
