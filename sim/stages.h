// sim/stages.h: the stages of one tick (sim/sim.h lists them), each a function of the scene, the
// state and the resources it uses, passed explicitly. The Simulator calls them in order; tests
// may call one alone.
#pragma once

#include <atomic>
#include <chrono>
#include <limits>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "planner/controller.h"
#include "planner/mission.h"
#include "sim/parallel.h"
#include "sim/scene.h"
#include "sim/sim.h"
#include "sim/world.h"

namespace uavsim {

// forwards events to every observer
class EventSink {
 public:
  explicit EventSink(std::span<TickObserver* const> observers) : observers_(observers) {}
  void emit(double t_s, std::string type, nlohmann::json data) const;
  void set(std::span<TickObserver* const> observers) { observers_ = observers; }

 private:
  std::span<TickObserver* const> observers_;
};

// The plan stage's scratch, sized once (per-UAV lists keep their capacity from tick to tick).
//
// How a tick's decisions are scheduled: UAV i depends on UAV j when it must see j's committed
// path (j is its senior under the paper's rule and within its interaction radius) or j is its
// leader (a wingman tracks the slot of its leader's next state). Levels follow: level(i) = 1 +
// the highest level of what it depends on. A level's UAVs depend on nothing in their own level,
// so they are decided in parallel; the levels go in order. Strangers avoid each other through
// their last commands held, so a swarm without a formation is one level.
struct PlanScratch {
  PredictionGrid grid;                 // the controller's
  bool needs_held = false;             // some avoidance rule reads a teammate's held command
  bool parallel = false;               // the controller is thread-safe and the pool has threads
  std::string controller_name;
  std::vector<std::uint8_t> member;    // formation members (the paper's rule applies among them)
  // some pair can be senior and junior (relation() gives kSenior): under "priority" with two
  // members or more, or "priority_all"; members are only ever lost, never gained
  bool seniors_possible = true;
  // Priority escalation: a junior whose controller found no way out (Decision::no_way_out) is
  // avoided by its seniors too, seen through its last command held, until a prediction horizon
  // after the last tick it had none (the paper's rule leaves a junior boxed in by two seniors,
  // or overtaken by one, no escape of its own). Set from this tick's decisions for the next.
  std::vector<double> escalated_until_s;
  std::vector<std::uint8_t> no_way_out;  // this tick's Decision::no_way_out, folded in next tick
  // UAV i is escalated at t: its seniors avoid it, and its held path is made for them
  bool escalated(std::size_t i, double t) const { return escalated_until_s[i] >= t; }
  // per UAV, this tick
  std::vector<std::vector<int>> near;  // teammates within the interaction radius, by index
  // The neighbour lists' candidates (a Verlet list, as molecular dynamics keeps one): per UAV,
  // every UAV whose centre was within cand_r[i] of it when the lists were last built (itself
  // included), ascending, with the centres then. A list holds every UAV within the radius
  // today while the radius plus how far the two have moved since stays within cand_r[i], so a
  // tick filters it instead of querying the grid; list_near rebuilds them all when any UAV's
  // radius could reach past its list's.
  std::vector<std::vector<int>> cand;
  std::vector<Eigen::Vector3d> cand_at;
  std::vector<double> cand_r;
  bool cand_valid = false;
  std::vector<double> radius;  // this tick's query radius
  std::vector<int> level;
  std::vector<int> by_level;           // UAVs by level, then by rank
  std::vector<std::size_t> level_start;
  std::vector<std::uint8_t> decided;
  std::vector<std::string> error;      // an invalid command's message
  std::atomic<bool> any_error{false};  // some UAV's error is set
  KinState leader_next;                // the leader's next state, once it has decided
  bool leader_next_valid = false;
  // a cache line of its own each: the threads write their vectors' ends on every query and
  // every teammate, and two workers' on one line made each write a transfer between the cores
  struct alignas(64) Worker {
    std::vector<int> in_box;
    std::vector<Teammate> teammates;
  };
  std::vector<Worker> workers;         // one per pool thread
};

// what the detect stage found over the tick just flown, for the measure stage; its per-UAV
// and per-thread vectors sized by Simulator::init_world (PlanScratch's by init_plan).
//
// Each watched pair's closest approach is taken on the thread that owns the pair's first UAV,
// and only what the metrics keep leaves it: each UAV's least separation, the closest pair of all
// and the pairs in contact, reduced per thread (a minimum is exact in any order, so any split gives
// the same bits). Before, the pairs were joined into one list on the calling thread and
// measured from it there: every pair of the other core's UAVs crossed between the cores twice.
struct DetectScratch {
  // each UAV's watched pairs (it first, ascending; those with a UAV gone from the world left
  // out); Simulator::watched_pairs() joins them on demand
  std::vector<std::vector<std::pair<int, int>>> pairs_of;
  std::vector<std::pair<int, int>> joined;  // watched_pairs()'s
  // per pool thread, a cache line of its own (PlanScratch::Worker says why): its query scratch,
  // and what its pairs found: per UAV of either end, the least separation (+inf where it found
  // none; folded into uav_min_m by the owner of the UAV, which puts the +inf back), its closest
  // pair and its pairs in contact
  struct alignas(64) Worker {
    std::vector<int> ids;
    std::vector<double> uav_min_m;
    ClosestPair closest;
    std::vector<std::pair<int, int>> contacts;
  };
  std::vector<Worker> workers;
  // each UAV's candidates for its watched pairs (the j > i whose swept bounds came within
  // watch + skin of its own at the last build, ascending) and the bounds then: list_near's
  // scheme (PlanScratch::cand) for boxes. A pair watched now was a candidate while the two
  // boxes' corners have moved by at most the skin between them since
  std::vector<std::vector<int>> cand;
  std::vector<Eigen::Vector3d> cand_lo, cand_hi;
  double cand_skin = 0.0;
  bool cand_valid = false;
  // over the tick: each UAV's least separation from any UAV it was watched with (+inf: none),
  // the closest pair of all, the pairs closer than their radii' sum (sorted)
  std::vector<double> uav_min_m;
  ClosestPair closest;
  std::vector<std::pair<int, int>> contacts_uav;
  std::vector<double> agl_m;  // each UAV's height above terrain at the tick's end
  double min_agl_m = std::numeric_limits<double>::infinity();  // the least of agl_m
  ContactReport contacts;
  bool interval = false;  // set by detect, consumed by measure
};

// the integrate stage's scratch, and the model prepared for each airframe
struct IntegrateScratch {
  std::vector<ModelStepper> steppers;  // one per distinct airframe
  std::vector<int> stepper_of;         // per UAV
  // the next state and the exact half-step, exchanged with SimState::uav and mid_m at the
  // commit (their buffers then hold what the tick before left: overwritten before they are read)
  std::vector<KinState> next;
  std::vector<Eigen::Vector3d> half;
  std::vector<double> path_increment;  // each UAV's path over the tick (exact half-steps)
  bool any_violation = false;
};

// formation manager: events, phases, targets (eq. 7)
void stage_targets(const Scene& scene, const FormationLimits& limits, SimState& s,
                   std::vector<Phase>& phase_before, const EventSink& events,
                   const WorldQuery* world, WorkerPool& pool);

// the pool's blocks (WorkerPool::run_blocks) as a RangeRunner (planner/ranges.h), for the
// per-UAV work of the formation manager, the metrics and the Bullet world: each UAV's data
// written and read by the thread that owns it in every stage
RangeRunner block_runner(WorkerPool& pool);

// The controller decides every UAV, in levels of independent UAVs (see PlanScratch) on the pool.
// Throws InputError naming the UAV and the tick on an invalid command or path (the first such
// UAV in level and priority order, so the same one for any thread count).
void stage_plan(const Scene& scene, SimState& s, Controller& controller, const WorldQuery& world,
                PlanScratch& scratch, const IntegrateScratch& models, WorkerPool& pool);

// the trajectory hash of the state at t, then every observer's on_tick
void stage_record(const Scene& scene, SimState& s, std::span<TickObserver* const> observers,
                  WorkerPool& pool);

// the model over [t, t + dt]; false on a non-finite state (reported, never recorded)
bool stage_integrate(const Scene& scene, SimState& s, const EventSink& events,
                     IntegrateScratch& scratch, WorkerPool& pool);

// Bullet bodies to the new poses, broadphase bounds to the tick's sweep
void stage_sync(const SimState& s, BulletWorld& world, WorkerPool& pool);

// contacts, continuous-time closest approaches and terrain clearance over the tick just
// integrated (the clock reads its end); the facts go to the measure stage
void stage_detect(const Scene& scene, SimState& s, BulletWorld& world, DetectScratch& scratch,
                  WorkerPool& pool);

// Every metric accumulates here, once a tick, after the plan stage: from the state at t and the
// command chosen at it, and from what integrate and detect found over the tick before
// (sim/metrics.h's accumulate). Counts collision episodes and reports them as events.
void stage_measure(const Scene& scene, SimState& s, DetectScratch& detect,
                   IntegrateScratch& integrate, const EventSink& events, WorkerPool& pool);

// counts a numerical fault of UAV i and emits its warning event
void report_non_finite(const Scene& scene, SimState& s, const EventSink& events, double t_s,
                       std::size_t i, const char* message);

// t = tick * dt, without accumulated drift
double tick_time(std::int64_t tick, double dt_s);

// The stage timer's clock: lap(stage) adds the time since the last lap (or since it was made)
// to that stage; nothing at all while the timer is off.
class StageClock {
 public:
  explicit StageClock(StageTimer& t) : t_(t) {
    if (t_.on) last_ = std::chrono::steady_clock::now();
  }
  void lap(Stage stage) {
    if (!t_.on) return;
    const auto now = std::chrono::steady_clock::now();
    t_.seconds[static_cast<std::size_t>(stage)] += std::chrono::duration<double>(now - last_).count();
    ++t_.runs[static_cast<std::size_t>(stage)];
    last_ = now;
  }
  // the next lap counts from here (after a stage that timed its own parts)
  void restart() {
    if (t_.on) last_ = std::chrono::steady_clock::now();
  }

 private:
  StageTimer& t_;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace uavsim
