#include "sim/stages.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "models/demand.h"
#include "planner/formation.h"
#include "planner/geometry.h"
#include "planner/priority.h"
#include "sim/spatial_grid.h"

namespace uavsim {

namespace {

// tolerance on model limits: round-off only
constexpr double kEps = 1e-9;

// The rule of the kept candidate lists (list_near's neighbours, stage_detect's watched pairs):
// an answer for UAV i now was within need_i + d_i + d_j of it when the lists were built (d: how
// far each has moved since; the triangle inequality, per axis for boxes), so every list still
// holds all its answers while need_i + d_i + max_j d_j, with a millimetre for rounding, stays
// within the reach it was built with (a NaN anywhere: the lists are rebuilt). Each thread takes
// the largest d and the least room over the UAVs it measures, so no list is read twice.

bool finite(const KinState& k) {
  return k.pos_m.allFinite() && std::isfinite(k.pitch_rad) && std::isfinite(k.yaw_rad) &&
         std::isfinite(k.speed_mps) && std::isfinite(k.pitch_rate_rps) &&
         std::isfinite(k.yaw_rate_rps);
}

std::string where(const Scene& scene, const SimState& s, int i) {
  char b[96];
  std::snprintf(b, sizeof b, "' (uavs[%d]) at tick %lld (t = %g s)", i,
                static_cast<long long>(s.tick), s.t_s);
  return "UAV '" + scene.uavs[static_cast<std::size_t>(i)].id + b;
}

// a controller's path: on the grid, starting where the UAV is, finite
std::string check_path(const Prediction& p, const PredictionGrid& grid, const KinState& k) {
  if (p.n != grid.samples)
    return "its path has " + std::to_string(p.n) + " samples; the grid has " +
           std::to_string(grid.samples) + " (sample_dt_s " + ParamSpec::number_text(grid.sample_dt_s) +
           ")";
  for (int j = 0; j <= p.n; ++j)
    if (!p.pos_m[static_cast<std::size_t>(j)].allFinite())
      return "its path's sample " + std::to_string(j) + " is not finite";
  if (p.pos_m[0] != k.pos_m) return "its path does not start at the UAV's position";
  return {};
}

// UAV i's attitude phasors as plan_prepare took them this tick (the paper model's; null for the
// point mass, which has none)
const PrimitiveTable::Phasors* attitude_of(const Scene& scene, const SimState& s, std::size_t i) {
  return scene.model == ModelKind::kPaper ? &s.attitude[i] : nullptr;
}

// UAV i's airframe as the hot loops read it: the model's copy, one for every UAV of the type
// (the scene's copies lie 200 bytes apart, a line or two each; equal by value)
const Airframe& airframe_of(const IntegrateScratch& models, std::size_t i) {
  return models.steppers[static_cast<std::size_t>(models.stepper_of[i])].airframe();
}

// the model's prediction of command c held from UAV i's state, on the grid, into UAV i's path
// in `out`
void fill_prediction(const Scene& scene, const IntegrateScratch& models, const SimState& s, int i,
                     const Command& c, PathStore& out) {
  const auto ui = static_cast<std::size_t>(i);
  const KinState& k = s.uav[ui];
  Eigen::Vector3d* pos = out.samples_of(ui);
  pos[0] = k.pos_m;
  models.steppers[static_cast<std::size_t>(models.stepper_of[ui])].predict(
      k, c, std::span<Eigen::Vector3d>(pos + 1, static_cast<std::size_t>(out.samples())),
      attitude_of(scene, s, ui));
}

}  // namespace

void EventSink::emit(double t_s, std::string type, nlohmann::json data) const {
  if (observers_.empty()) return;
  const Event e{t_s, std::move(type), std::move(data)};
  for (TickObserver* o : observers_) o->on_event(e);
}

double tick_time(std::int64_t tick, double dt) {
  // for dt = 1/k (0.1, 0.05, ...) as tick / k, which gives the double nearest the decimal time
  // (0.1 * 493 is 49.300000000000004, 493 / 10 is 49.3)
  const double k = std::round(1.0 / dt);
  if (k >= 1 && std::abs(1.0 / k - dt) <= 1e-15 * dt) return static_cast<double>(tick) / k;
  return static_cast<double>(tick) * dt;
}

void report_non_finite(const Scene& scene, SimState& s, const EventSink& events, double t_s,
                       std::size_t i, const char* message) {
  ++s.metrics.numerical_faults;
  events.emit(t_s, "warning",
              {{"kind", "non_finite_state"}, {"uav", scene.uavs[i].id}, {"message", message}});
}

RangeRunner block_runner(WorkerPool& pool) {
  if (pool.threads() == 1) return {};  // the body on the calling thread, whole
  return [&pool](std::size_t n, const RangeBody& body) {
    pool.run_blocks(n, [&](std::size_t b, std::size_t e, int) { body(b, e); });
  };
}

void stage_targets(const Scene& scene, const FormationLimits& limits, SimState& s,
                   std::vector<Phase>& phase_before, const EventSink& events,
                   const WorldQuery* world, WorkerPool& pool) {
  const Mission& m = scene.mission;
  MissionState& ms = s.mission;
  phase_before.assign(ms.phase.begin(), ms.phase.end());
  const int formation_before = ms.formation;
  const bool dispersed_before = ms.dispersed, assembled_before = ms.assembled;
  const int wp_before = ms.waypoint, leader_before = ms.leader;
  const std::int64_t reslots_before = ms.reslots;
  update_mission(m, limits, s.uav, s.t_s, scene.dt_s, ms, s.target, world, block_runner(pool));
  // each target's clearance over the terrain (the above-slot metric asks whether a slot is
  // clear; without a formation there is no slot, and the pass is not run)
  if (m.has_formation())
    pool.run_blocks(
        std::min(s.uav.size(), s.target_agl_m.size()), [&](std::size_t b, std::size_t e, int) {
          for (std::size_t i = b; i < e; ++i) {
            const double h = world ? world->terrain_height_below(
                                         s.target[i].pos_m, std::numeric_limits<double>::infinity())
                                   : -std::numeric_limits<double>::infinity();
            s.target_agl_m[i] = std::isfinite(h) ? s.target[i].pos_m.z() - h
                                                 : std::numeric_limits<double>::infinity();
          }
        });

  if (ms.waypoint != wp_before && s.tick > 0 && ms.leader >= 0)
    events.emit(s.t_s, "waypoint", {{"uav", scene.uavs[static_cast<std::size_t>(ms.leader)].id},
                                    {"waypoint", wp_before}});
  for (std::size_t i = 0; i < s.uav.size(); ++i)
    if (ms.lost[i] && phase_before[i] != Phase::kLost && phase_before[i] != Phase::kRemoved)
      events.emit(s.t_s, "lost", {{"uav", scene.uavs[i].id}, {"mode", ms.removed[i] ? "remove" : "fly_on"}});
  if (ms.reslots != reslots_before) {
    nlohmann::json slots = nlohmann::json::object();
    for (std::size_t i = 0; i < s.uav.size(); ++i)
      if (ms.slot_of[i] >= 0) slots[scene.uavs[i].id] = ms.slot_of[i];
    events.emit(s.t_s, "reslotted",
                {{"leader", ms.leader >= 0 ? nlohmann::json(scene.uavs[static_cast<std::size_t>(ms.leader)].id)
                                           : nlohmann::json()},
                 {"leader_changed", ms.leader != leader_before},
                 {"slots", slots}});
  }
  if (ms.formation != formation_before)
    events.emit(s.t_s, "formation_change", {{"formation", m.formations[ms.formation].name}});
  if (ms.dispersed && !dispersed_before) events.emit(s.t_s, "disperse", nlohmann::json::object());
  if (ms.assembled && !assembled_before)
    events.emit(s.t_s, "assembled", {{"formation", m.formations[ms.formation].name}});
  for (std::size_t i = 0; i < s.uav.size(); ++i) {
    if (ms.phase[i] != phase_before[i] && s.tick > 0)
      events.emit(s.t_s, "phase",
                  {{"uav", scene.uavs[i].id},
                   {"from", phase_name(phase_before[i])},
                   {"to", phase_name(ms.phase[i])}});
    if (ms.phase[i] == Phase::kLoiter && phase_before[i] != Phase::kLoiter)
      events.emit(s.t_s, "arrival", {{"uav", scene.uavs[i].id}});
  }
}

namespace {

// The per-UAV runs that feed the decisions (plan_prepare, list_near's lists) go to the threads
// from 32 UAVs, against the pool's default of 128: below it, on the caller alone, each write
// waited for a line the other core's decisions had read (scenes/swarm_100.json on 2 threads:
// prepare 0.029 -> 0.016 ms a tick, decide 0.152 -> 0.142; decide_levels' own threshold is 16)
constexpr std::size_t kPlanMinParallel = 32;

// one UAV's decision; writes only its own slots (and the leader's next state for UAV 0). Never
// inlined (clang would): tools/count splits a UAV-tick at its boundary
[[gnu::noinline]] void decide_one(const Scene& scene, SimState& s, Controller& controller,
                                  const WorldQuery& world, PlanScratch& ps,
                                  const IntegrateScratch& models, int i, int worker) {
  const auto ui = static_cast<std::size_t>(i);
  const MissionState& ms = s.mission;
  const KinState& k = s.uav[ui];
  const Airframe& a = airframe_of(models, ui);
  Observation obs;
  obs.uav = i;
  obs.rank = scene.priority.rank[ui];
  obs.t_s = s.t_s;
  obs.dt_s = scene.dt_s;
  obs.model = scene.model;
  obs.state = &k;
  obs.vel_mps = s.vel_mps[ui];
  obs.attitude = attitude_of(scene, s, ui);
  obs.airframe = &a;
  obs.target = s.target[ui];
  obs.target_time_s = s.t_s;
  obs.phase = ms.phase[ui];
  obs.frame_ahead = ms.ahead.n > 0 ? &ms.ahead : nullptr;
  // a wingman decided after its leader tracks the slot of the leader's committed next state
  if (obs.target.kind == Target::Kind::kSlot && ms.leader >= 0 &&
      ps.decided[static_cast<std::size_t>(ms.leader)]) {
    const auto& slot = ms.slots_body_m[static_cast<std::size_t>(ms.slot_of[ui])];
    obs.target =
        slot_target(ms.frame, ps.leader_next.pos_m, ps.leader_next.speed_mps, slot, scene.dt_s);
    obs.target_time_s = s.t_s + scene.dt_s;
  }
  std::vector<Teammate>& mates = ps.workers[static_cast<std::size_t>(worker)].teammates;
  // written in place (resized, never shrunk below its capacity): no temporary copied in
  const std::vector<int>& near = ps.near[ui];
  mates.resize(near.size());
  for (std::size_t q = 0; q < near.size(); ++q) {
    const int j = near[q];
    const auto uj = static_cast<std::size_t>(j);
    Teammate& t = mates[q];
    t.index = j;
    t.state = &s.uav[uj];
    t.airframe = &airframe_of(models, uj);
    t.vel_mps = s.vel_mps[uj];
    // a UAV that lost its link avoids nobody; the others see it as a stranger (not a member)
    const Relation rel = ms.lost[ui] ? Relation::kIgnore
                                     : relation(scene.avoidance, scene.priority, ps.member, i, j);
    t.avoid = rel != Relation::kIgnore;
    // a junior with no way out is avoided by its seniors too (PlanScratch::escalated_until_s)
    const bool escalated =
        !t.avoid && !ms.lost[ui] && ps.escalated(uj, s.t_s) &&
        relation(scene.avoidance, scene.priority, ps.member, j, i) == Relation::kSenior;
    t.avoid = t.avoid || escalated;
    t.stranger = rel == Relation::kMutual && scene.avoidance == Avoidance::kPriority;
    // a senior's path is the one it committed this tick (it is in an earlier level); anyone
    // else is seen through its last command held
    t.committed = rel == Relation::kSenior && ps.decided[uj];
    const bool held = ps.needs_held || escalated;
    t.path = t.committed ? s.committed.view(uj) : (held ? s.held.view(uj) : PathView{});
    t.path_bounds = t.committed ? &s.committed_bounds[uj] : (held ? &s.held_bounds[uj] : nullptr);
  }
  obs.teammates = mates;
  obs.world = &world;
  obs.obstacles = scene.obstacles;
  obs.grid = ps.grid;
  obs.worker = worker;

  const Decision d = controller.decide(obs);
  // a controller's output is input: checked before anything uses it
  if (const std::string e = check_command(scene.model, d.command); !e.empty()) {
    ps.error[ui] = "controller '" + ps.controller_name + "' gave " + where(scene, s, i) +
                   " an invalid command: " + e;
    ps.any_error.store(true, std::memory_order_relaxed);
    return;
  }
  if (d.has_path) {
    if (const std::string e = check_path(d.path, ps.grid, k); !e.empty()) {
      ps.error[ui] = "controller '" + ps.controller_name + "' gave " + where(scene, s, i) +
                     " an invalid path: " + e;
      ps.any_error.store(true, std::memory_order_relaxed);
      return;
    }
    std::copy_n(d.path.pos_m.begin(), d.path.n + 1, s.committed.samples_of(ui));
  } else {
    fill_prediction(scene, models, s, i, d.command, s.committed);
  }
  s.committed_bounds[ui] = bounds_of(s.committed.view(ui));
  s.cmd[ui] = d.command;
  s.trend[ui] = recorded_trend(scene.model, d.command);
  ps.no_way_out[ui] = d.no_way_out ? 1 : 0;
  // the leader flying a frame that climbs for terrain is avoiding terrain, though its own
  // controller feels no repulsion (the frame keeps it clear)
  const bool frame_terrain = ms.terrain_climb && obs.target.kind == Target::Kind::kVelocity;
  s.avoiding[ui] = d.avoiding || frame_terrain ? 1 : 0;
  command_rates(scene.model, a, k, d.command, scene.dt_s, &s.cmd_pitch_rate_rps[ui],
                &s.cmd_yaw_rate_rps[ui]);
  // the leader's next state exactly as integrate will produce it
  if (i == ms.leader)
    ps.leader_next =
        models.steppers[static_cast<std::size_t>(models.stepper_of[ui])].step(k, d.command, nullptr,
                                                                              obs.attitude);
}

// a UAV that left the world is not decided: it stays where it left, still
void gone(const Scene& scene, SimState& s, PlanScratch& ps, int i) {
  const auto ui = static_cast<std::size_t>(i);
  s.cmd[ui] = held_command(scene.model, s.uav[ui]);
  s.trend[ui] = recorded_trend(scene.model, s.cmd[ui]);
  ps.no_way_out[ui] = 0;
  s.avoiding[ui] = 0;
  s.cmd_pitch_rate_rps[ui] = s.cmd_yaw_rate_rps[ui] = 0;
  Eigen::Vector3d* pos = s.committed.samples_of(ui);
  std::fill_n(pos, s.committed.samples() + 1, s.uav[ui].pos_m);
  s.committed_bounds[ui] = bounds_of(s.committed.view(ui));
}

// the velocities, and the held paths (a teammate seen through its last command)
void plan_prepare(const Scene& scene, SimState& s, PlanScratch& ps, const IntegrateScratch& models,
                  WorkerPool& pool) {
  const std::size_t n = s.uav.size();
  // on the threads from kPlanMinParallel UAVs: each UAV's phasors, velocity and held path are
  // then written by the core that decides it and read there
  pool.run_blocks(
      n,
      [&](std::size_t b, std::size_t e, int) {
        for (std::size_t i = b; i < e; ++i) {
          // the lines this UAV's entries go into, claimed two UAVs ahead (prefetch_for_write)
          if (i + 2 < e) {
            const std::size_t j = i + 2;
            prefetch_for_write(&s.attitude[j], sizeof(s.attitude[j]));
            prefetch_for_write(&s.vel_mps[j], sizeof(s.vel_mps[j]));
            if (ps.needs_held) {
              prefetch_for_write(
                  s.held.samples_of(j),
                  sizeof(Eigen::Vector3d) * static_cast<std::size_t>(s.held.samples() + 1));
              prefetch_for_write(&s.held_bounds[j], sizeof(s.held_bounds[j]));
            }
          }
          // a lost UAV is no longer a formation member (the others avoid it as a stranger)
          if (s.mission.lost[i]) ps.member[i] = 0;
          // last tick's no-way-out decision escalates for a prediction horizon
          if (ps.seniors_possible && ps.no_way_out[i])
            ps.escalated_until_s[i] = s.t_s + ps.grid.horizon_s();
          const KinState& k = s.uav[i];
          if (scene.model == ModelKind::kPaper) {
            s.attitude[i] = PrimitiveTable::phasors(k.pitch_rad, k.yaw_rad);
            // the pitch's cos and sin read off its phasor, unit_phasor(pitch): the same calls,
            // so the same bits, one unit_phasor fewer
            const std::complex<double>& z = s.attitude[i].pitch;
            s.vel_mps[i] = k.speed_mps * heading_vector(z.real(), z.imag(), k.yaw_rad);
          } else {
            s.vel_mps[i] = k.speed_mps * heading_vector(k.pitch_rad, k.yaw_rad);
          }
          if (ps.needs_held || ps.escalated(i, s.t_s)) {
            fill_prediction(scene, models, s, static_cast<int>(i),
                            held_command(scene.model, s.uav[i]), s.held);
            s.held_bounds[i] = bounds_of(s.held.view(i));
          }
        }
      },
      kPlanMinParallel);
}

// every UAV's teammates within the controller's interaction radius, by index: the UAVs whose
// centres lie within r + 1 cm of its own (a centimetre to spare for rounding in the
// controller's own distance tests; SpatialGrid::within, the grid query's test). They are
// taken from each UAV's candidates (PlanScratch::cand), rebuilt from the grid when they could
// miss one (the rule above, with need_i = r_i and d the distance moved). The lists are built
// with a skin of kCandidateSkin times the radius: wider lists cost more to filter, narrower ones
// are rebuilt more often (scenes/swarm_1000.json: lists 1.5 times the neighbours, rebuilt one tick
// in nine). The result is the grid query's, exactly, at any thread count.
void list_near(const Scene& scene, const SimState& s, const Controller& controller,
               const WorldQuery& world, PlanScratch& ps, WorkerPool& pool) {
  constexpr double kCandidateSkin = 0.2;
  const MissionState& ms = s.mission;
  const std::size_t n = s.uav.size();
  if (n == 0) return;
  const bool was_valid = ps.cand_valid;
  // the most moved and the least room left (cand_r - radius - moved) over the UAVs: the lists
  // hold while the most moved plus a millimetre for rounding fits in the least room
  struct Room {
    double most_moved, least_room;
  };
  const Room room = pool.reduce_blocks(
      n, Room{0.0, std::numeric_limits<double>::infinity()},
      [&](std::size_t b, std::size_t e, Room& r) {
        for (std::size_t i = b; i < e; ++i) {
          const KinState& k = s.uav[i];
          ps.radius[i] = controller.interaction_radius_m(k, scene.uavs[i].airframe) + 0.01;
          const double moved = was_valid ? (k.pos_m - ps.cand_at[i]).norm() : 0.0;
          r.most_moved = std::max(r.most_moved, moved);
          r.least_room = std::min(r.least_room, ps.cand_r[i] - (ps.radius[i] + moved));
          if (std::isnan(moved) || std::isnan(ps.radius[i])) r.least_room = -1.0;  // rebuilt
        }
      },
      [](Room x, const Room& y) {
        return Room{std::max(x.most_moved, y.most_moved), std::min(x.least_room, y.least_room)};
      });
  const bool rebuild = !was_valid || !(room.most_moved + 1e-3 <= room.least_room);
  pool.run_blocks(
      n,
      [&](std::size_t b, std::size_t e, int w) {
        std::vector<int>& box = ps.workers[static_cast<std::size_t>(w)].in_box;
        for (std::size_t i = b; i < e; ++i) {
          const KinState& k = s.uav[i];
          std::vector<int>& cand = ps.cand[i];
          if (rebuild) {
            ps.cand_at[i] = k.pos_m;
            ps.cand_r[i] = ps.radius[i] * (1.0 + kCandidateSkin);
            box.clear();
            world.uavs_within(k.pos_m, ps.cand_r[i], box);
            SpatialGrid::sort_ids(box);
            cand.assign(box.begin(), box.end());
          }
          std::vector<int>& near = ps.near[i];
          near.clear();
          if (ms.removed[i]) continue;
          // each candidate written, kept only when it passes: no branch on the test
          near.resize(cand.size());
          const double r2 = ps.radius[i] * ps.radius[i];
          std::size_t kept = 0;
          for (int j : cand) {
            const auto uj = static_cast<std::size_t>(j);
            near[kept] = j;
            kept += static_cast<std::size_t>(uj != i) & static_cast<std::size_t>(!ms.removed[uj]) &
                    static_cast<std::size_t>(SpatialGrid::within(s.uav[uj].pos_m, k.pos_m, r2));
          }
          near.resize(kept);
        }
      },
      kPlanMinParallel);
  ps.cand_valid = true;
}

// levels, in priority order: each after what it depends on; then the UAVs by level, each level
// in priority order (a counting sort) into ps.by_level and ps.level_start
void order_levels(const Scene& scene, const SimState& s, PlanScratch& ps) {
  const std::size_t n = s.uav.size();
  const auto& order = scene.priority.order;
  const MissionState& ms = s.mission;
  const bool has_leader_slot = scene.mission.has_formation() && !ms.dispersed;
  // no UAV can be another's senior (a swarm of strangers, mutual avoidance, none) and no
  // wingman waits for its leader: one level, in priority order, without reading the lists
  if (!ps.seniors_possible && !has_leader_slot) {
    std::copy(order.begin(), order.end(), ps.by_level.begin());
    ps.level_start.assign({0, n});
    return;
  }
  int top = 0;
  for (int i : order) {
    const auto ui = static_cast<std::size_t>(i);
    int lv = 0;
    for (int j : ps.near[ui])
      if (relation(scene.avoidance, scene.priority, ps.member, i, j) == Relation::kSenior)
        lv = std::max(lv, ps.level[static_cast<std::size_t>(j)] + 1);
    if (has_leader_slot && ms.leader >= 0 && i != ms.leader &&
        s.target[ui].kind == Target::Kind::kSlot &&
        scene.priority.rank[static_cast<std::size_t>(ms.leader)] < scene.priority.rank[ui])
      lv = std::max(lv, ps.level[static_cast<std::size_t>(ms.leader)] + 1);
    ps.level[ui] = lv;
    top = std::max(top, lv);
  }
  ps.level_start.assign(static_cast<std::size_t>(top) + 2, 0);
  for (std::size_t i = 0; i < n; ++i) ++ps.level_start[static_cast<std::size_t>(ps.level[i]) + 1];
  for (std::size_t l = 1; l < ps.level_start.size(); ++l) ps.level_start[l] += ps.level_start[l - 1];
  std::vector<std::size_t> fill(ps.level_start.begin(), ps.level_start.end() - 1);
  for (int i : order) ps.by_level[fill[static_cast<std::size_t>(ps.level[static_cast<std::size_t>(i)])]++] = i;
}

// level by level: every UAV of a level decided (in parallel when the controller allows), then
// marked decided for the next. In parallel, each thread starts on one contiguous block of the
// level's priority order (run_blocks), as every per-UAV stage does: a UAV and its near
// teammates (near in index in a swarm laid out as the shipped ones are) stay on one core, tick
// after tick (1.10x at 1000 UAVs on 2 threads against items handed out dynamically), and a
// thread done with its block takes the last chunks of the other's (1.09x more: the two cores
// here do not run equally fast, and the blocks' costs differ).
void decide_levels(const Scene& scene, SimState& s, Controller& controller, const WorldQuery& world,
                   PlanScratch& ps, const IntegrateScratch& models, WorkerPool& pool) {
  const MissionState& ms = s.mission;
  for (std::size_t l = 0; l + 1 < ps.level_start.size(); ++l) {
    const std::size_t b0 = ps.level_start[l], e0 = ps.level_start[l + 1];
    auto body = [&](std::size_t b, std::size_t e, int w) {
      for (std::size_t k = b0 + b; k < b0 + e; ++k) {
        const int i = ps.by_level[k];
        if (ms.removed[static_cast<std::size_t>(i)]) {
          gone(scene, s, ps, i);
        } else {
          decide_one(scene, s, controller, world, ps, models, i, w);
        }
      }
    };
    if (ps.parallel)
      pool.run_blocks(e0 - b0, body, 16);
    else
      body(0, e0 - b0, 0);
    // the first invalid command in priority order within the level stops the run (the pool's
    // return orders the flag's store before this load)
    for (std::size_t k = b0; ps.any_error.load(std::memory_order_relaxed) && k < e0; ++k) {
      const auto ui = static_cast<std::size_t>(ps.by_level[k]);
      if (!ps.error[ui].empty()) {
        std::string e = std::move(ps.error[ui]);
        for (std::string& x : ps.error) x.clear();
        ps.any_error.store(false, std::memory_order_relaxed);
        throw InputError(e);
      }
    }
    for (std::size_t k = b0; k < e0; ++k) ps.decided[static_cast<std::size_t>(ps.by_level[k])] = 1;
  }
}

}  // namespace

void stage_plan(const Scene& scene, SimState& s, Controller& controller, const WorldQuery& world,
                PlanScratch& ps, const IntegrateScratch& models, WorkerPool& pool) {
  StageClock clock(s.timer);
  plan_prepare(scene, s, ps, models, pool);
  ps.decided.assign(s.uav.size(), 0);
  controller.begin_tick(TickView{s.tick, s.t_s, scene.dt_s, s.uav, s.target, s.mission.phase});
  clock.lap(Stage::kPlanPrepare);
  list_near(scene, s, controller, world, ps, pool);
  clock.lap(Stage::kPlanNeighbours);
  order_levels(scene, s, ps);
  clock.lap(Stage::kPlanLevels);
  decide_levels(scene, s, controller, world, ps, models, pool);
  clock.lap(Stage::kPlanDecide);
}

void stage_record(const Scene& scene, SimState& s, std::span<TickObserver* const> observers,
                  WorkerPool& pool) {
  const std::size_t n = s.uav.size();
  // the trajectory hash over the state bytes of every tick (sim/run_format.h defines it): each
  // UAV's word in parallel, folded in scene order
  pool.run_blocks(n, [&](std::size_t b, std::size_t e, int) {
    for (std::size_t i = b; i < e; ++i) {
      const KinState& k = s.uav[i];
      s.hash_words[i] =
          hash_uav(k.pos_m, k.pitch_rad, k.yaw_rad, k.speed_mps, s.cmd_pitch_rate_rps[i],
                   s.cmd_yaw_rate_rps[i], s.trend[i], s.target[i].pos_m, s.mission.phase[i]);
    }
  });
  s.hash = hash_fold(s.hash, hash_word(s.t_s));
  for (std::size_t i = 0; i < n; ++i) s.hash = hash_fold(s.hash, s.hash_words[i]);
  for (TickObserver* o : observers) o->on_tick(scene, s);
}

bool stage_integrate(const Scene& scene, SimState& s, const EventSink& events,
                     IntegrateScratch& is, WorkerPool& pool) {
  const double dt = scene.dt_s;
  const std::size_t n = s.uav.size();
  // the model for every UAV at once, into the next state's buffers; and the first UAV (the
  // least index: a minimum, the same for any split) whose step came out non-finite (n: none),
  // and whether any broke a limit
  struct Faults {
    std::size_t first_bad;
    bool violated;
  };
  const Faults faults = pool.reduce_blocks(
      n, Faults{n, false},
      [&](std::size_t b, std::size_t e, Faults& f) {
        for (std::size_t i = b; i < e; ++i) {
          // the next buffers' lines, claimed two UAVs ahead: detect and the planner's start read
          // them on the other core when they held the state before last (prefetch_for_write)
          if (i + 2 < e) {
            prefetch_for_write(&is.next[i + 2], sizeof(KinState));
            prefetch_for_write(&is.half[i + 2], sizeof(Eigen::Vector3d));
            prefetch_for_write(&is.path_increment[i + 2], sizeof(double));
          }
          // the model prepared for the UAV's airframe, and its copy of the airframe
          const ModelStepper& model = is.steppers[static_cast<std::size_t>(is.stepper_of[i])];
          const Airframe& a = model.airframe();  // airframe_of's
          const KinState& cur = s.uav[i];
          // the attitude phasors plan_prepare took from this same state
          Eigen::Vector3d half;
          const KinState nx = model.step(cur, s.cmd[i], &half, attitude_of(scene, s, i));
          if (!finite(nx) || !half.allFinite()) f.first_bad = std::min(f.first_bad, i);
          // model limits (Table 1): speed range, rates, pitch limit, acceleration
          const double accel = (nx.speed_mps - cur.speed_mps) / dt;
          f.violated = f.violated || nx.speed_mps < a.speed_min_mps - kEps ||
                       nx.speed_mps > a.speed_max_mps + kEps ||
                       std::abs(s.cmd_pitch_rate_rps[i]) > a.pitch_rate_max_rps + kEps ||
                       std::abs(s.cmd_yaw_rate_rps[i]) > a.yaw_rate_max_rps + kEps ||
                       std::abs(nx.pitch_rad) > a.pitch_limit_rad + kEps ||
                       accel > a.accel_up_mps2 + 1e-6 || -accel > a.accel_down_mps2 + 1e-6;
          // gone from the world: it stays where it left
          const bool gone = s.mission.removed[i] != 0;
          is.next[i] = gone ? cur : nx;
          is.half[i] = gone ? cur.pos_m : half;
          is.path_increment[i] =
              (is.half[i] - cur.pos_m).norm() + (is.next[i].pos_m - is.half[i]).norm();
        }
      },
      [](Faults x, const Faults& y) {
        return Faults{std::min(x.first_bad, y.first_bad), x.violated || y.violated};
      },
      512);
  // a non-finite state stops the run before anything is committed
  if (faults.first_bad < n) {
    report_non_finite(scene, s, events, s.t_s + dt, faults.first_bad,
                      "the model produced a non-finite state; run stopped");
    return false;
  }
  // The commit: the state at t becomes the previous one, and the next state the current, by
  // exchanging the buffers. Each UAV's entries stay where the thread that stepped it wrote
  // them (a copy on the threads moved 170 bytes a UAV twice over, and touched every line once
  // more a tick)
  std::swap(s.prev, s.uav);
  std::swap(s.uav, is.next);
  std::swap(s.mid_m, is.half);
  is.any_violation = faults.violated;
  return true;
}

void stage_sync(const SimState& s, BulletWorld& world, WorkerPool& pool) {
  world.sync(s.prev, s.uav, block_runner(pool));
}

void stage_detect(const Scene& scene, SimState& s, BulletWorld& world, DetectScratch& ds,
                  WorkerPool& pool) {
  // the tick just integrated spans [t0, t0 + dt]; the clock already reads its end
  const double dt = scene.dt_s, t0 = s.t_s - dt;
  world.detect(s.prev, s.uav, ds.contacts);
  // continuous-time separation: closest approach over the tick's two exact half-steps, every
  // pair in parallel; and every UAV's height above the terrain
  const std::size_t n = s.uav.size();
  UAVSIM_ASSERT(ds.cand.size() == n &&
                ds.workers.size() == static_cast<std::size_t>(pool.threads()));
  // each UAV's pairs from its candidates (DetectScratch::cand), rebuilt from the grid when they
  // could miss one (the rule above: bounds overlapping within watch now overlapped within
  // watch + D_i + D_j at the build, D the most any corner of a UAV's bounds has moved since,
  // so the lists hold while D_i + max_j D_j stays within the skin: while 2 max D does). A skin
  // of a fifth of the watch distance: scenes/swarm_1000.json rebuilds them one tick in four,
  // lists 1.4 times the pairs (twice the skin took 7 % off the stage, with longer lists)
  const double watch = scene.separation_watch_m;
  const bool was_valid = ds.cand_valid;
  // the most any corner of a UAV's bounds moved since the build (a NaN kept: the lists rebuilt)
  auto nan_max = [](double x, double y) {
    return std::isnan(x) ? x : (std::isnan(y) ? y : std::max(x, y));
  };
  const double d = pool.reduce_blocks(
      n, 0.0,
      [&](std::size_t b, std::size_t e, double& most) {
        for (std::size_t i = b; i < e; ++i) {
          const int ii = static_cast<int>(i);
          const double moved =
              was_valid ? std::max((world.swept_lo(ii) - ds.cand_lo[i]).cwiseAbs().maxCoeff(),
                                   (world.swept_hi(ii) - ds.cand_hi[i]).cwiseAbs().maxCoeff())
                        : 0.0;
          most = nan_max(most, moved);
        }
      },
      nan_max);
  const bool rebuild = !was_valid || !(d + d + 1e-3 <= ds.cand_skin);  // NaN: rebuilt
  if (rebuild) ds.cand_skin = 0.2 * watch;
  const auto& removed = s.mission.removed;
  pool.run_blocks(
      n,
      [&](std::size_t b, std::size_t e, int w) {
        DetectScratch::Worker& wk = ds.workers[static_cast<std::size_t>(w)];
        for (std::size_t i = b; i < e; ++i) {
          const int ii = static_cast<int>(i);
          std::vector<std::pair<int, int>>& out = ds.pairs_of[i];
          std::vector<int>& cand = ds.cand[i];
          if (rebuild) {
            ds.cand_lo[i] = world.swept_lo(ii);
            ds.cand_hi[i] = world.swept_hi(ii);
            out.clear();
            world.pairs_of(ii, watch + ds.cand_skin, wk.ids, out);
            cand.clear();
            for (const auto& p : out) cand.push_back(p.second);
          }
          out.clear();
          if (removed[i]) continue;  // gone from the world: watched with nobody
          Eigen::Vector3d qlo, qhi;
          world.watch_box(ii, watch, qlo, qhi);
          // each candidate written, kept only when it passes: no branch on the test
          out.resize(cand.size());
          std::size_t kept = 0;
          for (int j : cand) {
            out[kept] = {ii, j};
            kept += static_cast<std::size_t>(
                        SpatialGrid::overlaps(world.swept_lo(j), world.swept_hi(j), qlo, qhi)) &
                    static_cast<std::size_t>(!removed[static_cast<std::size_t>(j)]);
          }
          out.resize(kept);
          // the closest approach of each, and what the metrics keep of it
          const double ri = scene.uavs[i].airframe.collision_radius_m;
          for (const auto& p : out) {
            const int j = p.second;
            const auto uj = static_cast<std::size_t>(j);
            double s1 = 0, s2 = 0;
            const double d1 =
                closest_approach(s.prev[i].pos_m, s.mid_m[i], s.prev[uj].pos_m, s.mid_m[uj], &s1);
            const double d2 =
                closest_approach(s.mid_m[i], s.uav[i].pos_m, s.mid_m[uj], s.uav[uj].pos_m, &s2);
            const double dm = std::min(d1, d2);
            wk.uav_min_m[i] = std::min(wk.uav_min_m[i], dm);
            wk.uav_min_m[uj] = std::min(wk.uav_min_m[uj], dm);
            const ClosestPair c{dm, ii, j, t0 + dt * (d1 <= d2 ? 0.5 * s1 : 0.5 + 0.5 * s2)};
            if (c.before(wk.closest)) wk.closest = c;
            if (dm < ri + scene.uavs[uj].airframe.collision_radius_m)
              wk.contacts.emplace_back(ii, j);
          }
        }
      },
      512);
  ds.cand_valid = true;
  if (std::find(removed.begin(), removed.end(), 1) != removed.end()) {  // they left the world
    std::erase_if(ds.contacts.terrain, [&](int i) { return removed[static_cast<std::size_t>(i)] != 0; });
    std::erase_if(ds.contacts.obstacles, [&](const std::pair<int, int>& p) {
      return removed[static_cast<std::size_t>(p.first)] != 0;
    });
  }
  // each UAV's least separation, from every thread's pairs, and its height above the terrain
  constexpr double kInf = std::numeric_limits<double>::infinity();
  ds.min_agl_m = pool.reduce_blocks(
      n, kInf,
      [&](std::size_t b, std::size_t e, double& lowest) {
        double least = kInf;  // in a register: the stores to agl_m may alias `lowest`
        for (std::size_t i = b; i < e; ++i) {
          double m = kInf;
          for (DetectScratch::Worker& wk : ds.workers) {
            m = std::min(m, wk.uav_min_m[i]);
            if (wk.uav_min_m[i] != kInf)  // its line left clean
              wk.uav_min_m[i] = kInf;
          }
          ds.uav_min_m[i] = m;
          ds.agl_m[i] = removed[i] ? kInf : world.height_above_terrain(s.uav[i].pos_m);
          least = std::min(least, ds.agl_m[i]);
        }
        lowest = std::min(lowest, least);
      },
      [](double x, double y) { return std::min(x, y); });
  // the threads' pairs' findings, in thread order (a minimum, or a set sorted afterwards)
  ds.closest = {};
  ds.contacts_uav.clear();
  for (DetectScratch::Worker& wk : ds.workers) {
    if (wk.closest.before(ds.closest)) ds.closest = wk.closest;
    ds.contacts_uav.insert(ds.contacts_uav.end(), wk.contacts.begin(), wk.contacts.end());
    wk.closest = {};
    wk.contacts.clear();
  }
  std::sort(ds.contacts_uav.begin(), ds.contacts_uav.end());
  ds.interval = true;
}

void stage_measure(const Scene& scene, SimState& s, DetectScratch& ds, IntegrateScratch& is,
                   const EventSink& events, WorkerPool& pool) {
  Metrics& m = s.metrics;
  // (s.trend: each UAV's recorded trend, written with its command in the plan stage)
  TickFacts f;
  f.t_s = s.t_s;
  f.interval = ds.interval;
  f.uav = s.uav;
  f.target = s.target;
  f.phase = s.mission.phase;
  f.cmd_pitch_rate_rps = s.cmd_pitch_rate_rps;
  f.cmd_yaw_rate_rps = s.cmd_yaw_rate_rps;
  f.trend = s.trend;
  f.avoiding = s.avoiding;
  f.path_increment_m = is.path_increment;
  f.violated = is.any_violation;
  f.uav_min_separation_m = ds.uav_min_m;
  f.closest = ds.closest;
  f.min_agl_m = ds.min_agl_m;
  f.target_agl_m = s.target_agl_m;
  f.assembled = s.mission.assembled;
  f.reassembled_after_s = s.mission.reassembled_after_s;
  accumulate(m, scene, f, block_runner(pool));
  if (!ds.interval) return;
  ds.interval = false;

  // collision episodes: a pair closer than r_i + r_j counts once until it is apart again
  const double t = s.t_s;
  // (detect's lists are sorted, as the last tick's kept here)
  for (const auto& p : ds.contacts_uav) {
    if (!std::binary_search(s.pairs_in_contact.begin(), s.pairs_in_contact.end(), p)) {
      ++m.collisions;
      events.emit(t, "collision",
                  {{"kind", "uav"},
                   {"uavs", {scene.uavs[p.first].id, scene.uavs[p.second].id}},
                   {"uav_index", {p.first, p.second}},
                   {"separation_m", (s.uav[p.first].pos_m - s.uav[p.second].pos_m).norm()}});
    }
  }
  // an episode ends when the pair is apart again (the renderer and viewer draw the span)
  for (const auto& p : s.pairs_in_contact)
    if (!std::binary_search(ds.contacts_uav.begin(), ds.contacts_uav.end(), p))
      events.emit(t, "collision_end",
                  {{"kind", "uav"},
                   {"uavs", {scene.uavs[p.first].id, scene.uavs[p.second].id}},
                   {"uav_index", {p.first, p.second}}});
  s.pairs_in_contact.assign(ds.contacts_uav.begin(), ds.contacts_uav.end());

  // terrain: Bullet contacts and sweeps
  std::vector<std::uint8_t>& tc = s.terrain_contact;
  std::size_t k = 0;
  for (std::size_t i = 0; i < tc.size(); ++i) {
    const bool touching =
        k < ds.contacts.terrain.size() && ds.contacts.terrain[k] == static_cast<int>(i);
    if (touching) ++k;
    if (touching && !tc[i]) {
      ++m.terrain_collisions;
      events.emit(t, "collision",
                  {{"kind", "terrain"}, {"uav", scene.uavs[i].id}, {"height_above_terrain_m", ds.agl_m[i]}});
    }
    if (!touching && tc[i])
      events.emit(t, "collision_end", {{"kind", "terrain"}, {"uav", scene.uavs[i].id}});
    tc[i] = touching;
  }
  // static obstacles
  const auto& obstacles = ds.contacts.obstacles;
  for (const auto& p : obstacles) {
    if (!std::binary_search(s.obstacle_contacts.begin(), s.obstacle_contacts.end(), p)) {
      ++m.obstacle_collisions;
      events.emit(t, "collision",
                  {{"kind", "obstacle"}, {"uav", scene.uavs[p.first].id}, {"obstacle", p.second}});
    }
  }
  for (const auto& p : s.obstacle_contacts)
    if (!std::binary_search(obstacles.begin(), obstacles.end(), p))
      events.emit(t, "collision_end",
                  {{"kind", "obstacle"}, {"uav", scene.uavs[p.first].id}, {"obstacle", p.second}});
  s.obstacle_contacts.assign(obstacles.begin(), obstacles.end());
}

}  // namespace uavsim
