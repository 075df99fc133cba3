// sim/sim.h: the simulation state and the tick loop (MuJoCo's mjData and mj_step).
//
// One tick is a fixed sequence of stages (sim/stages.h), each a function of the scene, the state
// and the resources it works through, all passed explicitly:
//   targets   formation manager: mission events, phases, every UAV's target (eq. 7)
//   plan      the controller, UAVs in priority order; each sees its teammates and the committed
//             paths of those decided before it (planner/controller.h)
//   record    metrics of the state at t; observers get a row per UAV: the state at t and the
//             command chosen at it
//   integrate the model (models/model.h) over [t, t + dt]; limits and finiteness checked
//   sync      Bullet bodies moved, broadphase bounds refreshed to the tick's sweep
//   detect    contacts, continuous-time separation, terrain clearance
// Record comes before integrate (not last, as in mj_step) because a CSV row pairs a state with
// the command chosen at it. Everything a tick touches is allocated when the Simulator is built.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "models/model.h"
#include "planner/controller.h"
#include "planner/mission.h"
#include "sim/metrics.h"
#include "sim/parallel.h"
#include "sim/run_format.h"
#include "sim/scene.h"

namespace uavsim {

class BulletWorld;

// The tick's stages as the stage timer names them, in the order they run; plan in its four parts
// (sim/stages.cpp: stage_plan)
enum class Stage : std::uint8_t {
  kTargets,
  kPlanPrepare,     // velocities, attitude phasors, held predictions
  kPlanNeighbours,  // every UAV's teammates within the controller's interaction radius
  kPlanLevels,      // the priority levels
  kPlanDecide,      // the controller's decisions, level by level
  kMeasure,
  kRecord,
  kIntegrate,
  kSync,
  kDetect,
};
inline constexpr std::size_t kStageCount = static_cast<std::size_t>(Stage::kDetect) + 1;
// "targets", "plan.prepare", "plan.neighbours", "plan.levels", "plan.decide", "measure", ...
const char* stage_name(Stage s);

// Wall time per stage, summed over the ticks (MuJoCo's mjData.timer). Taken only when
// SimOptions::time_stages asks for it; it observes and decides nothing, so no result depends on
// it. Each stage counts the times it ran: the run's last tick ends after record.
struct StageTimer {
  bool on = false;
  std::array<double, kStageCount> seconds{};   // by Stage
  std::array<std::int64_t, kStageCount> runs{};  // by Stage
  double seconds_of(Stage s) const { return seconds[static_cast<std::size_t>(s)]; }
  std::int64_t runs_of(Stage s) const { return runs[static_cast<std::size_t>(s)]; }
};

// Every UAV's predicted path on one grid, each its samples + 1 positions back to back (PathView):
// the memory a tick's decisions read and write per UAV, without the room a Prediction keeps for
// the longest grid (README "Scale": 455 -> 278 MB at 100 000 UAVs, whose tick ran 1.07x).
class PathStore {
 public:
  // `uavs` paths of `samples` + 1 positions, every one at the origin
  void assign(std::size_t uavs, int samples) {
    n_ = samples;
    stride_ = static_cast<std::size_t>(samples) + 1;
    pos_.assign(uavs * stride_, Eigen::Vector3d::Zero());
  }
  int samples() const { return n_; }
  PathView view(std::size_t i) const { return {pos_.data() + i * stride_, n_}; }
  Eigen::Vector3d* samples_of(std::size_t i) { return pos_.data() + i * stride_; }

 private:
  std::vector<Eigen::Vector3d> pos_;
  int n_ = 0;
  std::size_t stride_ = 0;
};

// Everything that changes during a run. Per-UAV arrays in scene order, sized once.
struct SimState {
  std::int64_t tick = 0;
  double t_s = 0.0;
  // hot, per tick
  std::vector<KinState> uav;           // state at t
  std::vector<KinState> prev;          // state at t - dt
  std::vector<Eigen::Vector3d> mid_m;  // position at t - dt/2 (exact), for the continuous checks
  std::vector<Eigen::Vector3d> vel_mps;  // velocity at t (speed along the heading)
  std::vector<PrimitiveTable::Phasors> attitude;  // the paper model's attitude phasors at t
  std::vector<Command> cmd;            // command chosen at t
  // its trend as recorded (zero for the point-mass model), written with cmd in the plan stage
  std::vector<Trend> trend;
  std::vector<std::uint8_t> avoiding;  // the controller steered clear of something at t
  // each target's height above the terrain at t (with a formation; +inf without one)
  std::vector<double> target_agl_m;
  std::vector<double> cmd_pitch_rate_rps, cmd_yaw_rate_rps;  // rates applied over [t, t + dt]
  std::vector<Target> target;                                // targets at t (recorded)
  PathStore committed;  // paths committed at t (the controller's, or command held)
  PathStore held;       // last command held from t (when an avoidance rule needs it)
  std::vector<PathBounds> committed_bounds, held_bounds;  // bounds_of() each
  MissionState mission;
  // contact bookkeeping for episode counting (sorted)
  std::vector<std::pair<int, int>> pairs_in_contact;
  std::vector<std::pair<int, int>> obstacle_contacts;
  std::vector<std::uint8_t> terrain_contact;
  std::uint64_t hash = kHashSeed;  // the trajectory hash of the ticks recorded so far
  std::vector<std::uint64_t> hash_words;  // scratch: each UAV's hash word this tick
  Metrics metrics;
  StageTimer timer;  // wall time per stage (SimOptions::time_stages)
};

// Receives the run as it happens (recorders, tests, tools).
class TickObserver {
 public:
  virtual ~TickObserver() = default;
  // after the plan stage: s.uav and s.cmd* hold the state at s.t_s and the command chosen at it
  virtual void on_tick(const Scene& scene, const SimState& s) = 0;
  virtual void on_event(const Event& e) = 0;
};

using ProgressFn = std::function<void(std::int64_t tick, std::int64_t ticks)>;

struct SimOptions {
  // who decides: null flies the scene's controller (Scene::controller)
  std::shared_ptr<Controller> controller;
  // every observer sees every tick and event, in this order
  std::vector<TickObserver*> observers;
  // worker threads for the tick (0: every hardware thread). The run is byte-identical for any
  // number: decisions are split only between UAVs that cannot see each other's this tick.
  int threads = 0;
  // time every stage of every tick into SimState::timer (a clock read a stage)
  bool time_stages = false;
};

class Simulator {
 public:
  // shares the scene: it cannot be changed or freed under a running simulation
  explicit Simulator(std::shared_ptr<const Scene> scene, SimOptions opts = {});
  // copies the scene
  explicit Simulator(const Scene& scene, TickObserver* observer = nullptr);
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  void add_observer(TickObserver* o);

  // Runs one tick. Returns false once the run is over (the final row was recorded) or stopped.
  // Throws InputError, naming the UAV and the tick, when the controller returns an invalid
  // command (or path); the run is then over and nothing of the tick was recorded.
  bool step();
  // Runs to the end, or until *stop becomes true (the run then ends early, not completed).
  const Metrics& run(const std::atomic<bool>* stop = nullptr, const ProgressFn& progress = {});
  bool finished() const { return finished_; }

  const SimState& state() const { return s_; }
  // "state64:<hex>" of the ticks so far (sim/run_format.h): what `uavsim run` prints at the end
  std::string trajectory_hash() const { return hash_text(s_.hash); }
  // Replaces UAV i's current state (fault-injection tests and tools; not used by runs).
  // The next tick plans and integrates from it (the world's neighbour grid is rebuilt with it);
  // a non-finite value is caught before it is used (a numerical fault: the run stops). A finite
  // state a scene could not give (a position beyond kWorldExtent_m of the origin, a speed
  // outside kStartSpeed's range) throws InputError naming the UAV, the key and what is valid,
  // as the scene reader words it, and the state stays as it was.
  void override_state(int i, const KinState& k);
  const Scene& scene() const { return *scene_; }
  const std::shared_ptr<const Scene>& scene_ptr() const { return scene_; }
  const BulletWorld& world() const { return *world_; }
  // the pairs whose separation the last tick measured in continuous time (i < j, sorted; those
  // of BulletWorld::pairs_within(separation_watch_m) among the UAVs still in the world), joined
  // from each UAV's on every call: the reference holds until the next call or step()
  const std::vector<std::pair<int, int>>& watched_pairs() const;
  // the formation manager's limits and look-ahead for this run (planner/mission.h)
  const FormationLimits& formation_limits() const;
  Controller& controller() { return *controller_; }
  int threads() const;

 private:
  struct Resources;
  // the constructor's steps, in order
  void init_state();
  void init_controller();
  void init_world();
  void init_plan();
  void init_integrate();
  void finish(bool completed, std::string reason);

  std::shared_ptr<const Scene> scene_;
  std::vector<TickObserver*> observers_;
  std::shared_ptr<Controller> controller_;
  SimState s_;
  std::unique_ptr<BulletWorld> world_;
  std::unique_ptr<Resources> res_;
  std::unique_ptr<WorkerPool> pool_;
  bool finished_ = false;
  // the state has not been checked for non-finite values since it was last set from outside
  // (the scene's start, override_state): step() checks it then, and only then, since integrate
  // never commits a non-finite state. A scan every tick read every UAV's state on the calling
  // thread, and the next commit on the thread that owns it had to take each line back
  bool state_unchecked_ = true;
};

}  // namespace uavsim
