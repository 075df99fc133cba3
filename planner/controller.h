// planner/controller.h: the seam between the tick loop and any decision-maker (MuJoCo's
// mjcb_control, ARGoS's controller plugins, Drake's controller interfaces).
//
// Each tick the simulator decides every UAV once, in priority order (section 4.2): a UAV's
// Observation lists the teammates near it, and for those decided earlier this tick their
// committed predicted paths, so a junior can keep clear of what its seniors will do. A
// controller returns the model's command (models/model.h) and, optionally, the path it predicts
// for it; without one the simulator predicts "command held" with the model itself. The priority
// protocol, the neighbour lists and the validation of commands are the simulator's; a controller
// only decides. The paper's APF planner (planner/apf_planner.h) and a geometric guidance law
// (planner/guidance.h) are the built-in controllers; users add their own in C++ (derive from
// Controller) or in Python (uavsim.Simulator(scene, controller=callable)).
//
// Frames: everything here is in the inertial frame (x east, y north, z up; metres, radians,
// seconds) unless a name says otherwise.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "models/airframe.h"
#include "models/kinematics.h"
#include "models/model.h"
#include "models/params.h"
#include "planner/geometry.h"
#include "planner/mission.h"
#include "planner/world_query.h"

namespace uavsim {

// the sample grid every predicted path is given on: t + k * sample_dt_s, k = 0 .. samples
struct PredictionGrid {
  static constexpr int kMaxSamples = 48;
  double sample_dt_s = 0.5;
  int samples = 6;  // 1 .. kMaxSamples
  double horizon_s() const { return sample_dt_s * samples; }
};

// Predicted positions of one UAV at t + k * sample_dt_s, k = 0 .. n (k = 0: now).
struct Prediction {
  std::array<Eigen::Vector3d, PredictionGrid::kMaxSamples + 1> pos_m;
  int n = 0;
};
// `from`'s n + 1 samples into `to` (not the whole array: a copy of the struct moves all of it)
inline void copy_samples(const Prediction& from, Prediction& to) {
  to.n = from.n;
  std::copy_n(from.pos_m.begin(), from.n + 1, to.pos_m.begin());
}

// A predicted path as the simulator keeps it: its n + 1 samples pos_m[0 .. n] (k = 0: now) and
// nothing more, every UAV's back to back in one array (a Prediction holds room for the most
// samples a grid can have, 1184 bytes, where the shipped grids use 7 samples, 168 bytes).
// Read-only, valid for the decide() call it is given to; false when there is no path (nullptr
// converts to that). Not an aggregate, so that a Teammate{...} written for a Prediction pointer
// fails to compile instead of spreading its values over the view's members.
struct PathView {
  const Eigen::Vector3d* pos_m = nullptr;
  int n = 0;
  PathView() = default;
  PathView(std::nullptr_t) {}  // NOLINT: no path, as a null pointer was
  PathView(const Eigen::Vector3d* pos, int samples) : pos_m(pos), n(samples) {}
  explicit operator bool() const { return pos_m != nullptr; }
};
inline PathView view_of(const Prediction& p) { return {p.pos_m.data(), p.n}; }

// the box around a path's samples pos_m[0 .. m] (m <= p.n; default all of them)
struct PathBounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
};
inline PathBounds bounds_of(const PathView& p, int m = -1) {
  if (m < 0) m = p.n;
  PathBounds b{p.pos_m[0], p.pos_m[0]};
  for (int j = 1; j <= m; ++j) {
    b.lo = b.lo.cwiseMin(p.pos_m[j]);
    b.hi = b.hi.cwiseMax(p.pos_m[j]);
  }
  return b;
}
inline PathBounds bounds_of(const Prediction& p, int m = -1) { return bounds_of(view_of(p), m); }

// one teammate near the deciding UAV
struct Teammate {
  int index = -1;                      // scene index
  const KinState* state = nullptr;     // at t
  const Airframe* airframe = nullptr;
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();  // speed along the heading, at t
  // its path over the grid: committed this tick when `committed`, else the model's prediction of
  // its last command held (none, false, when no avoidance rule in this run needs one)
  PathView path;
  bool committed = false;  // it was decided earlier this tick
  bool avoid = false;      // the avoidance rule says the deciding UAV must keep clear of it
  bool stranger = false;   // avoided as strangers are, not by priority (see planner/priority.h)
  const PathBounds* path_bounds = nullptr;  // bounds_of(path) (null: not given)
};

// what one decision sees
struct Observation {
  int uav = 0;   // scene index of the deciding UAV
  int rank = 0;  // its priority rank (0 = highest)
  double t_s = 0, dt_s = 0.1;
  ModelKind model = ModelKind::kPaper;
  const KinState* state = nullptr;  // own state at t
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();  // own velocity at t (speed along the heading)
  // the paper model's attitude phasors of `state` (PrimitiveTable::phasors), taken once a tick
  // for the model, the held predictions and the planner; null for the point-mass model
  const PrimitiveTable::Phasors* attitude = nullptr;
  const Airframe* airframe = nullptr;
  // where to go: the formation manager's target for this UAV (a wingman's slot with its velocity,
  // a target area, an orbit, or the leader's commanded velocity). Its position refers to time
  // target_time_s and moves on with target.vel_mps.
  Target target;
  double target_time_s = 0;
  // the formation frame predicted ahead from t_s along the route (null when not in formation),
  // as far as frame_ahead_s() asks: terrain look-ahead beyond a primitive follows it rather
  // than flying straight on
  const FrameAhead* frame_ahead = nullptr;
  Phase phase = Phase::kAssemble;
  std::span<const Teammate> teammates;  // every teammate within interaction_radius_m, by index
  const WorldQuery* world = nullptr;    // terrain and obstacles (never null in a simulation)
  std::span<const Obstacle> obstacles;  // indexed as WorldQuery::obstacles_in_box reports them
  PredictionGrid grid;
  int worker = 0;  // the worker thread deciding (0 .. ControllerSetup::workers - 1)
};

// what a controller returns for one UAV
struct Decision {
  Command command;
  bool has_path = false;  // `path` is set (on the observation's grid, path.pos_m[0] = own pos)
  Prediction path;
  double cost = 0;  // the controller's own score of the command, for diagnostics (0 if none)
  // the command steers clear of a teammate, terrain or an obstacle (the altitude-discipline
  // metric does not count such ticks)
  bool avoiding = false;
  // no command this controller weighed keeps the UAV out of contact (every one predicts it):
  // its seniors then avoid it too, for a prediction horizon after the last such tick (priority
  // escalation, sim/stages.h)
  bool no_way_out = false;
};

// given once, before the first tick
struct ControllerSetup {
  int uavs = 0;
  int workers = 1;  // decide() may be called from this many threads at once (see thread_safe())
  ModelKind model = ModelKind::kPaper;
  double dt_s = 0.1;
  std::span<const Airframe> airframes;  // scene order
  double max_speed_mps = 0;             // the fastest airframe in the scene
  double max_radius_m = 0;              // the largest collision radius in the scene
  bool has_terrain = false, has_obstacles = false;
};

// the whole swarm at the start of a tick, for controllers that decide everyone at once (the
// spans hold for this tick: the simulator may hand over other buffers the next)
struct TickView {
  std::int64_t tick = 0;
  double t_s = 0, dt_s = 0.1;
  std::span<const KinState> states;
  std::span<const Target> targets;
  std::span<const Phase> phases;
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual const char* name() const = 0;
  // sized once before the first tick (per-UAV memory, per-worker scratch); also called to restart
  virtual void reset(const ControllerSetup& setup) = 0;
  // the prediction grid this controller plans on (every path in a run uses it)
  virtual PredictionGrid grid() const { return {}; }
  // how far around a UAV (centre to centre) teammates matter to its decision this tick: the
  // simulator lists every teammate whose centre is within that distance in
  // Observation::teammates (and none much beyond it)
  virtual double interaction_radius_m(const KinState& s, const Airframe& a) const = 0;
  // once per tick before any decide(): a controller that decides the whole swarm at once (a
  // Python policy, an optimiser) does its work here and returns it from decide()
  virtual void begin_tick(const TickView& view) { (void)view; }
  // decides one UAV. Touches only that UAV's own memory and the observation's worker's scratch.
  virtual Decision decide(const Observation& obs) = 0;
  // true when decide() may run for different UAVs on different workers at the same time
  virtual bool thread_safe() const { return false; }
  // how far ahead (s) decide() reads Observation::frame_ahead: the simulator predicts the
  // formation frame that far each tick (at most FrameAhead::kHorizonS, 20 s) and no further.
  // Default: all of it. Valid: >= 0 (0: not read).
  virtual double frame_ahead_s() const { return FrameAhead::kHorizonS; }
};

// ---- the built-in controllers ----

struct ControllerInfo {
  const char* name;         // scene "controller": {"type": name}, --controller name
  const char* description;  // one line (`uavsim controllers`)
  std::vector<ParamSpec> params;  // its tunables, in the order run_scene.json writes them
  // empty when `values` (one per param, table order) are acceptable together, else
  // "<key>: what is valid"
  std::string (*validate)(std::span<const double> values);
  std::unique_ptr<Controller> (*make)(std::span<const double> values);
};

// every controller this process knows: the built-ins ("apf" first, the default), then the ones
// registered (plugins, embedding programs), in registration order
std::span<const ControllerInfo> builtin_controllers();
// null when there is none of that name
const ControllerInfo* find_controller(const std::string& name);
// "apf, guidance", for messages
std::string controller_names();
// Adds a controller (before any scene naming it is loaded; not thread-safe). Returns "" on
// success, else why not (an empty or taken name, params without keys).
std::string register_controller(const ControllerInfo& info);

// A controller plugin is a shared library exporting
//   extern "C" void uavsim_plugin_register(uavsim::PluginAddFn add);
// which calls add(info) once per controller it provides (tools/examples/cpp/ has one). It is
// built against the same uavsim headers and compiler.
using PluginAddFn = void (*)(const ControllerInfo& info);
inline constexpr const char* kPluginEntry = "uavsim_plugin_register";

// The plugin interface's version: one more whenever the layout or meaning of what a plugin and
// the simulator hand each other changes (Controller's virtual functions, ControllerInfo,
// ControllerSetup, TickView, Observation, Teammate, Decision, Prediction, Command, KinState,
// Airframe, ParamSpec). Every library built with this header exports it (uavsim_plugin_abi,
// below), and a plugin whose version differs from the simulator's, or that exports none (built
// before there was one), is refused with a message saying to rebuild it: calling into it would
// read its objects with the wrong layout. 2: Teammate::path is a PathView (was a Prediction
// pointer).
inline constexpr int kPluginAbi = 2;
inline constexpr const char* kPluginAbiSymbol = "uavsim_plugin_abi";
}  // namespace uavsim

// defined in every library that includes this header (one copy per library: inline), so a
// plugin needs nothing of its own to state which interface it was built against
extern "C" [[gnu::used]] inline int uavsim_plugin_abi() { return uavsim::kPluginAbi; }

namespace uavsim {

// a controller type and its parameter values (one per ControllerInfo::params entry)
struct ControllerSpec {
  std::string type = "apf";
  std::vector<double> values;  // empty: the type's defaults
  // the values with defaults filled in
  std::vector<double> resolved() const;
  std::unique_ptr<Controller> make() const;
};

}  // namespace uavsim
