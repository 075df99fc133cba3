// sim/stages.h: the stages of one tick (sim/sim.h lists them), each a function of the scene, the
// state and the resources it uses, passed explicitly. The Simulator calls them in order; tests
// may call one alone.
#pragma once

#include <span>
#include <string>
#include <utility>
#include <vector>

#include "planner/controller.h"
#include "planner/mission.h"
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

// the plan stage's scratch, sized once
struct PlanScratch {
  std::vector<int> in_box;             // world query result
  std::vector<Teammate> teammates;     // one observation's
  std::vector<std::uint8_t> decided;   // per UAV, this tick
  PredictionGrid grid;                 // the controller's
  bool needs_held = false;             // some avoidance rule reads an undecided teammate's path
  std::string controller_name;
};

// the detect stage's scratch
struct DetectScratch {
  std::vector<std::pair<int, int>> watch_pairs;
  ContactReport contacts;
};

// formation manager: events, phases, targets (eq. 7); formation-error metrics of the state at t
void stage_targets(const Scene& scene, const FormationLimits& limits, SimState& s,
                   std::vector<Phase>& phase_before, const EventSink& events);

// the controller decides every UAV in priority order. Throws InputError naming the UAV and the
// tick on an invalid command or path.
void stage_plan(const Scene& scene, SimState& s, Controller& controller, const WorldQuery& world,
                PlanScratch& scratch);

// metrics of the state at t and the command chosen at it; then every observer's on_tick
void stage_record(const Scene& scene, SimState& s, std::span<TickObserver* const> observers);

// the model over [t, t + dt]; false on a non-finite state (reported, never recorded)
bool stage_integrate(const Scene& scene, SimState& s, const EventSink& events);

// Bullet bodies to the new poses, broadphase bounds to the tick's sweep
void stage_sync(const SimState& s, BulletWorld& world);

// contacts and continuous-time separation over the tick just integrated (the clock reads its end)
void stage_detect(const Scene& scene, SimState& s, BulletWorld& world, DetectScratch& scratch,
                  const EventSink& events);

// counts a numerical fault of UAV i and emits its warning event
void report_non_finite(const Scene& scene, SimState& s, const EventSink& events, double t_s,
                       std::size_t i, const char* message);

// t = tick * dt, without accumulated drift
double tick_time(std::int64_t tick, double dt_s);

}  // namespace uavsim
