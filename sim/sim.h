// sim/sim.h: the simulation state and the tick loop (MuJoCo's mjData and mj_step).
//
// One tick is a fixed sequence of stages, each a function of (const Scene&, SimState&) plus the
// resources it works through (the Bullet world, the planner's scratch):
//   targets   formation manager: mission events, phases, every UAV's target (eq. 7)
//   plan      APF planner, UAVs in priority order; each sees its seniors' committed primitives
//   record    a row per UAV: the state at t and the command chosen at t
//   integrate the model (eq. 4-6) over [t, t + dt]; limits and finiteness checked
//   sync      Bullet bodies moved, broadphase bounds refreshed to the tick's sweep
//   detect    contacts, continuous-time separation, terrain clearance, metrics
// Record comes before integrate (not last, as in mj_step) because a CSV row pairs a state with
// the command chosen at it. Everything a tick touches is allocated when the Simulator is built.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "planner/apf_planner.h"
#include "planner/mission.h"
#include "sim/metrics.h"
#include "sim/run_format.h"
#include "sim/scene.h"
#include "sim/world.h"

namespace uavsim {

// Everything that changes during a run. Per-UAV arrays in scene order, sized once.
struct SimState {
  std::int64_t tick = 0;
  double t_s = 0.0;
  // hot, per tick
  std::vector<KinState> uav;           // state at t
  std::vector<KinState> prev;          // state at t - dt
  std::vector<Eigen::Vector3d> mid_m;  // position at t - dt/2 (exact), for the continuous checks
  std::vector<Trend> cmd;              // trend chosen at t (paper model)
  std::vector<Eigen::Vector3d> vel_cmd_mps;  // velocity chosen at t (point-mass model)
  std::vector<double> cmd_pitch_rate_rps, cmd_yaw_rate_rps;  // rates applied over [t, t + dt]
  std::vector<Target> target;                                // targets at t (recorded)
  std::vector<Prediction> pred;                              // primitives chosen at t
  std::vector<PlannerMemory> memory;
  MissionState mission;
  // contact bookkeeping for episode counting (sorted)
  std::vector<std::pair<int, int>> pairs_in_contact, pairs_in_contact_next;
  std::vector<std::pair<int, int>> obstacle_contacts, obstacle_contacts_next;
  std::vector<std::uint8_t> terrain_contact;
  Metrics metrics;
};

// Receives the run as it happens (the recorders).
class TickObserver {
 public:
  virtual ~TickObserver() = default;
  // after the plan stage: s.uav and s.cmd* hold the state at s.t_s and the command chosen at it
  virtual void on_tick(const Scene& scene, const SimState& s) = 0;
  virtual void on_event(const Event& e) = 0;
};

using ProgressFn = std::function<void(std::int64_t tick, std::int64_t ticks)>;

class Simulator {
 public:
  explicit Simulator(const Scene& scene, TickObserver* observer = nullptr);
  ~Simulator();

  // Runs one tick. Returns false once the run is over (the final row was recorded) or stopped.
  bool step();
  // Runs to the end, or until *stop becomes true (the run then ends early, not completed).
  const Metrics& run(const std::atomic<bool>* stop = nullptr, const ProgressFn& progress = {});

  const SimState& state() const { return s_; }
  // Replaces UAV i's current state (fault-injection tests and tools; not used by runs).
  // The next tick plans and integrates from it; a non-finite value is caught by integrate.
  void override_state(int i, const KinState& k) { s_.uav[i] = k; }
  const Scene& scene() const { return scene_; }
  const BulletWorld& world() const { return *world_; }

 private:
  void emit(double t_s, std::string type, nlohmann::json data);
  // counts a numerical fault of UAV i and emits its warning event
  void report_non_finite(double t_s, std::size_t i, const char* message);
  void stage_targets();
  void stage_plan();
  void stage_record();
  bool stage_integrate();
  void stage_sync();
  void stage_detect();
  void finish(bool completed, std::string reason);

  const Scene& scene_;
  TickObserver* observer_;
  SimState s_;
  std::unique_ptr<BulletWorld> world_;
  ApfPlanner planner_;
  PlanContext ctx_;
  std::vector<std::pair<int, int>> watch_pairs_;  // scratch
  ContactReport contacts_;                        // scratch
  std::vector<Phase> phase_before_;               // scratch
  std::vector<Airframe> airframes_;               // scene order, for the planner
  FormationLimits limits_;
  bool finished_ = false;
};

// Runs a scene with no files written: metrics and the trajectory hash (tests, sweeps, bench).
Metrics run_headless(const Scene& scene, const std::atomic<bool>* stop = nullptr);

}  // namespace uavsim
