#include "sim/sim.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "models/demand.h"
#include "sim/errors.h"
#include "sim/stages.h"
#include "sim/world.h"

namespace uavsim {

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::kTargets: return "targets";
    case Stage::kPlanPrepare: return "plan.prepare";
    case Stage::kPlanNeighbours: return "plan.neighbours";
    case Stage::kPlanLevels: return "plan.levels";
    case Stage::kPlanDecide: return "plan.decide";
    case Stage::kMeasure: return "measure";
    case Stage::kRecord: return "record";
    case Stage::kIntegrate: return "integrate";
    case Stage::kSync: return "sync";
    case Stage::kDetect: return "detect";
  }
  return "?";
}

// what the stages work through, besides the scene and the state
struct Simulator::Resources {
  EventSink events{{}};
  FormationLimits limits;
  PlanScratch plan;
  DetectScratch detect;
  IntegrateScratch integrate;
  std::vector<Phase> phase_before;
  std::vector<Airframe> airframes;  // scene order, for the controller's setup
};

Simulator::Simulator(const Scene& scene, TickObserver* observer)
    : Simulator(std::make_shared<const Scene>(scene),
                SimOptions{nullptr,
                           observer ? std::vector<TickObserver*>{observer} : std::vector<TickObserver*>{},
                           0}) {}

Simulator::Simulator(std::shared_ptr<const Scene> scene, SimOptions opts)
    : scene_(std::move(scene)),
      observers_(std::move(opts.observers)),
      controller_(std::move(opts.controller)),
      res_(std::make_unique<Resources>()),
      pool_(std::make_unique<WorkerPool>(opts.threads > 0 ? opts.threads : hardware_threads())) {
  UAVSIM_DEMAND(scene_ != nullptr && !scene_->uavs.empty() && opts.threads >= 0);
  if (!controller_) controller_ = scene_->controller.make();
  init_state();
  s_.timer.on = opts.time_stages;
  init_controller();
  init_world();
  init_plan();
  init_integrate();
}

// the state at t = 0: every UAV where the scene puts it, nothing commanded yet
void Simulator::init_state() {
  const Scene& sc = *scene_;
  const std::size_t n = sc.size();
  s_.uav.resize(n);
  for (std::size_t i = 0; i < n; ++i) s_.uav[i] = sc.uavs[i].initial;
  s_.prev = s_.uav;
  s_.mid_m.resize(n);
  s_.vel_mps.resize(n);
  s_.attitude.resize(n);
  s_.cmd.assign(n, Command{});
  s_.trend.assign(n, Trend{});
  s_.avoiding.assign(n, 0);
  s_.target_agl_m.assign(n, std::numeric_limits<double>::infinity());
  s_.cmd_pitch_rate_rps.assign(n, 0.0);
  s_.cmd_yaw_rate_rps.assign(n, 0.0);
  s_.target.assign(n, Target{});
  s_.committed_bounds.assign(n, PathBounds{});
  s_.mission.reset(sc.mission, s_.uav, sc.priority.rank);
  s_.terrain_contact.assign(n, 0);
  s_.pairs_in_contact.reserve(16);
  s_.metrics.per_uav.assign(n, UavMetrics{});
  s_.hash_words.assign(n, 0);
  Resources& r = *res_;
  r.events.set(observers_);
  r.phase_before.reserve(n);
  r.airframes.reserve(n);
  for (const auto& u : sc.uavs) r.airframes.push_back(u.airframe);
  // every airframe a slot must serve bounds how the formation frame may turn
  r.limits = FormationLimits::from(sc.mission, r.airframes);
}

// the controller told about the run, and how far ahead it reads the formation frame
void Simulator::init_controller() {
  const Scene& sc = *scene_;
  Resources& r = *res_;
  ControllerSetup setup;
  setup.uavs = static_cast<int>(sc.size());
  setup.workers = pool_->threads();
  setup.model = sc.model;
  setup.dt_s = sc.dt_s;
  setup.airframes = r.airframes;
  for (const auto& u : sc.uavs) {
    setup.max_speed_mps = std::max(setup.max_speed_mps, u.airframe.speed_max_mps);
    setup.max_radius_m = std::max(setup.max_radius_m, u.airframe.collision_radius_m);
  }
  setup.has_terrain = sc.heightmap.has_value();
  setup.has_obstacles = !sc.obstacles.empty();
  controller_->reset(setup);
  // the formation frame is predicted as far ahead as the controller reads it
  const double ahead_s = controller_->frame_ahead_s();
  if (!(ahead_s >= 0))  // NaN too
    throw InputError("controller '" + std::string(controller_->name()) +
                     "' gave frame_ahead_s() = " + std::to_string(ahead_s) +
                     ": valid are seconds >= 0 (at most " +
                     std::to_string(static_cast<int>(FrameAhead::kHorizonS)) + " are predicted)");
  r.limits.frame_ahead_s = std::min(ahead_s, FrameAhead::kHorizonS);
}

// Bullet's world, its neighbour grid's cells about as large as the controller's neighbour
// queries reach, and every UAV's height above the terrain at t = 0
void Simulator::init_world() {
  const Scene& sc = *scene_;
  const std::size_t n = sc.size();
  double cell_m = 500.0;
  for (std::size_t i = 0; i < n; ++i)
    cell_m = std::max(cell_m, controller_->interaction_radius_m(s_.uav[i], sc.uavs[i].airframe));
  world_ = std::make_unique<BulletWorld>(sc, std::min(0.5 * cell_m, 1e5));
  world_->sync(s_.uav, s_.uav);
  DetectScratch& d = res_->detect;
  d.agl_m.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    d.agl_m[i] = world_->height_above_terrain(s_.uav[i].pos_m);
    d.min_agl_m = std::min(d.min_agl_m, d.agl_m[i]);
  }
  // per UAV, as init_plan sizes the neighbour lists: the watched pairs' candidates (built on
  // the first detect) and what each pool thread finds
  d.pairs_of.assign(n, {});
  d.workers.assign(static_cast<std::size_t>(pool_->threads()), {});
  for (DetectScratch::Worker& w : d.workers)
    w.uav_min_m.assign(n, std::numeric_limits<double>::infinity());
  d.uav_min_m.assign(n, std::numeric_limits<double>::infinity());
  d.cand.assign(n, {});
  d.cand_lo.assign(n, Eigen::Vector3d::Zero());
  d.cand_hi.assign(n, Eigen::Vector3d::Zero());
  d.cand_valid = false;
}

// the plan stage: the controller's grid, who is a formation member, and whether any avoidance
// rule reads a teammate's last command held
void Simulator::init_plan() {
  const Scene& sc = *scene_;
  const std::size_t n = sc.size();
  PlanScratch& p = res_->plan;
  p.grid = controller_->grid();
  UAVSIM_DEMAND(p.grid.samples >= 1 && p.grid.samples <= PredictionGrid::kMaxSamples &&
                p.grid.sample_dt_s > 0);
  p.controller_name = controller_->name();
  // formation members: every UAV of a mission with a formation (the leader and its wingmen)
  p.member.assign(n, sc.mission.has_formation() ? 1 : 0);
  p.seniors_possible = n > 1 && (sc.avoidance == Avoidance::kPriorityAll ||
                                 (sc.avoidance == Avoidance::kPriority &&
                                  std::count(p.member.begin(), p.member.end(), 1) >= 2));
  // some pair avoids mutually: every UAV under "mutual", strangers under "priority"
  // (a UAV lost mid-flight becomes one)
  const bool loses = std::any_of(sc.mission.events.begin(), sc.mission.events.end(), [](const MissionEvent& e) {
    return e.action == MissionEvent::Action::kLose;
  });
  const bool strangers = loses || std::find(p.member.begin(), p.member.end(), 0) != p.member.end();
  p.needs_held = n > 1 && (sc.avoidance == Avoidance::kMutual ||
                           (sc.avoidance == Avoidance::kPriority && strangers));
  // held paths also for an escalated junior (PlanScratch::escalated_until_s), when some pair
  // can be senior and junior
  s_.committed.assign(n, p.grid.samples);
  if (p.needs_held || p.seniors_possible) {
    s_.held.assign(n, p.grid.samples);
    s_.held_bounds.assign(n, PathBounds{});
  }
  p.parallel = controller_->thread_safe() && pool_->threads() > 1;
  p.near.assign(n, {});
  p.cand.assign(n, {});
  p.cand_at.assign(n, Eigen::Vector3d::Zero());
  p.cand_r.assign(n, 0.0);
  p.cand_valid = false;
  p.radius.assign(n, 0.0);
  p.level.assign(n, 0);
  p.escalated_until_s.assign(n, -std::numeric_limits<double>::infinity());
  p.no_way_out.assign(n, 0);
  p.by_level.assign(n, 0);
  p.error.assign(n, {});
  p.workers.assign(static_cast<std::size_t>(pool_->threads()), {});
}

// the integrate stage: the model prepared per distinct airframe (UAVs of one type share it)
void Simulator::init_integrate() {
  const Scene& sc = *scene_;
  const std::size_t n = sc.size();
  IntegrateScratch& g = res_->integrate;
  g.stepper_of.assign(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const std::vector<double> va = values_of(airframe_fields(), sc.uavs[i].airframe);
    std::size_t t = 0;
    while (t < g.steppers.size() && values_of(airframe_fields(), g.steppers[t].airframe()) != va)
      ++t;
    if (t == g.steppers.size())
      g.steppers.emplace_back(sc.model, sc.uavs[i].airframe, sc.dt_s, res_->plan.grid.sample_dt_s);
    g.stepper_of[i] = static_cast<int>(t);
  }
  g.next.resize(n);
  g.path_increment.assign(n, 0.0);
  g.half.resize(n);
}

Simulator::~Simulator() = default;

int Simulator::threads() const { return pool_->threads(); }
const FormationLimits& Simulator::formation_limits() const { return res_->limits; }
const std::vector<std::pair<int, int>>& Simulator::watched_pairs() const {
  DetectScratch& d = res_->detect;
  d.joined.clear();  // by the first, then the second, as pairs_within gives them
  for (const auto& p : d.pairs_of) d.joined.insert(d.joined.end(), p.begin(), p.end());
  return d.joined;
}

void Simulator::add_observer(TickObserver* o) {
  UAVSIM_DEMAND(o != nullptr);
  observers_.push_back(o);
  res_->events.set(observers_);
}

void Simulator::override_state(int i, const KinState& k) {
  UAVSIM_DEMAND(i >= 0 && static_cast<std::size_t>(i) < s_.uav.size());
  // a finite state is held to a scene's own bounds, in its words; a non-finite one is taken (a
  // fault to inject, caught by the next tick). Beyond them the planner's predictions overflow
  auto refuse = [&](const char* key, const std::string& what) {
    throw InputError("override_state: UAV '" + scene_->uavs[static_cast<std::size_t>(i)].id +
                     "' (uavs[" + std::to_string(i) + "]) " + key + ": " + what);
  };
  // (a non-finite axis left out: the others are still held to the bound)
  const Eigen::Vector3d finite_axes =
      k.pos_m.unaryExpr([](double v) { return std::isfinite(v) ? v : 0.0; });
  if (!within_world(finite_axes)) refuse("position_m", kWithinWorld);
  if (std::isfinite(k.speed_mps) && !kStartSpeed.in_range(k.speed_mps))
    refuse(kStartSpeed.key, "is " + ParamSpec::number_text(k.speed_mps) + "; must lie in " +
                                kStartSpeed.range_text());
  s_.uav[static_cast<std::size_t>(i)] = k;
  state_unchecked_ = true;
  // the world sees it where it now is (a non-finite one stops the next tick before any query)
  if (k.pos_m.allFinite()) world_->sync(s_.prev, s_.uav);
}

void Simulator::finish(bool completed, std::string reason) {
  finished_ = true;
  s_.metrics.completed = completed;
  s_.metrics.stop_reason = std::move(reason);
  s_.metrics.ticks = s_.tick;
  s_.metrics.sim_time_s = s_.t_s;
  s_.metrics.trajectory_hash = hash_text(s_.hash);
}

// never inlined (clang's link-time optimisation would, into the run loop): tools/count reads a
// tick's cost at its boundary
[[gnu::noinline]] bool Simulator::step() {
  if (finished_) return false;
  const Scene& sc = *scene_;
  Resources& r = *res_;
  // a non-finite state is caught the tick it appears (integrate refuses to produce one; this
  // catches one injected from outside) and never reaches the record stage
  for (std::size_t i = 0; state_unchecked_ && i < s_.uav.size(); ++i) {
    if (!std::isfinite(s_.uav[i].speed_mps) || !s_.uav[i].pos_m.allFinite() ||
        !std::isfinite(s_.uav[i].pitch_rad) || !std::isfinite(s_.uav[i].yaw_rad) ||
        !std::isfinite(s_.uav[i].pitch_rate_rps) || !std::isfinite(s_.uav[i].yaw_rate_rps)) {
      report_non_finite(sc, s_, r.events, s_.t_s, i, "non-finite state; run stopped");
      finish(false, "non-finite state");
      return false;
    }
  }
  state_unchecked_ = false;
  StageClock clock(s_.timer);
  stage_targets(sc, r.limits, s_, r.phase_before, r.events, world_.get(), *pool_);
  clock.lap(Stage::kTargets);
  try {
    stage_plan(sc, s_, *controller_, *world_, r.plan, r.integrate, *pool_);  // times its parts
  } catch (...) {
    finish(false, "invalid controller command");
    throw;
  }
  clock.restart();
  stage_measure(sc, s_, r.detect, r.integrate, r.events, *pool_);
  clock.lap(Stage::kMeasure);
  stage_record(sc, s_, observers_, *pool_);
  clock.lap(Stage::kRecord);
  if (s_.tick >= sc.ticks()) {
    finish(true, "");
    return false;
  }
  if (!stage_integrate(sc, s_, r.events, r.integrate, *pool_)) {
    finish(false, "non-finite state");
    return false;
  }
  clock.lap(Stage::kIntegrate);
  stage_sync(s_, *world_, *pool_);
  clock.lap(Stage::kSync);
  ++s_.tick;
  s_.t_s = tick_time(s_.tick, sc.dt_s);
  stage_detect(sc, s_, *world_, r.detect, *pool_);
  clock.lap(Stage::kDetect);
  return true;
}

const Metrics& Simulator::run(const std::atomic<bool>* stop, const ProgressFn& progress) {
  const auto t0 = std::chrono::steady_clock::now();
  const Scene& sc = *scene_;
  Resources& r = *res_;
  const std::int64_t total = sc.ticks();
  const std::int64_t every = std::max<std::int64_t>(1, total / 200);
  while (step()) {
    if (stop && stop->load(std::memory_order_relaxed)) {
      // record the state reached, so nothing computed is lost
      stage_targets(sc, r.limits, s_, r.phase_before, r.events, world_.get(), *pool_);
      stage_plan(sc, s_, *controller_, *world_, r.plan, r.integrate, *pool_);
      stage_measure(sc, s_, r.detect, r.integrate, r.events, *pool_);
      stage_record(sc, s_, observers_, *pool_);
      finish(false, "interrupted");
      r.events.emit(s_.t_s, "warning",
                    {{"kind", "interrupted"},
                     {"message", "run interrupted; outputs hold the ticks done"}});
      break;
    }
    if (progress && s_.tick % every == 0) progress(s_.tick, total);
  }
  if (progress) progress(s_.tick, total);
  s_.metrics.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return s_.metrics;
}

}  // namespace uavsim
