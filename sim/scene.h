// sim/scene.h: a scene: everything constant about one simulation (MuJoCo's mjModel).
//
// Loaded from a JSON file (comments allowed; format in scenes/README.md), validated completely,
// then never changed: the tick loop takes it as `const Scene&`.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "models/airframe.h"
#include "models/kinematics.h"
#include "models/params.h"
#include "planner/controller.h"
#include "planner/geometry.h"
#include "planner/mission.h"
#include "planner/priority.h"
#include "sim/errors.h"
#include "sim/heightmap.h"

namespace uavsim {

struct UavSpec {
  std::string id;
  Airframe airframe;
  KinState initial;  // position, attitude, speed (rates zero)
};

struct TerrainSpec {
  enum class Kind { kFlat, kHeightmap } kind = Kind::kFlat;
  double ground_z_m = 0.0;          // kFlat: the ground plane's height
  std::filesystem::path heightmap;  // kHeightmap: resolved path of the PNG
};

// What a scene must achieve; checked by tests and `uavsim check`. The keys are the expect keys of
// sim/metrics.h's table (e.g. "min_separation_m", "max_assembly_time_s", "all_arrive"); a key
// not given is not checked.
struct Expectations {
  std::map<std::string, double> want;  // expect key -> bound (all_arrive: 1)
  bool empty() const { return want.empty(); }
  std::optional<double> get(const std::string& key) const;
};

// Randomized variants of a scene for `uavsim sweep` (issue: collision regression).
struct SweepSpec {
  Eigen::Vector3d position_jitter_m = Eigen::Vector3d::Zero();  // uniform +- per axis
  double yaw_jitter_deg = 0.0;                                  // uniform +-
  double speed_jitter_mps = 0.0;                                // uniform +-, clamped to limits
  // a variant is feasible when its starts are at least this far apart ...
  double min_start_separation_m = 0.0;
  // ... and no pair flying straight on from its start comes within 2 R_o sooner than this
  double min_time_to_conflict_s = 0.0;
  int runs = 100;
};

struct Scene {
  std::filesystem::path file;  // where it was loaded from (for messages)
  std::string name;
  std::string description;
  double dt_s = 0.1;
  double duration_s = 120.0;
  std::uint64_t seed = 1;
  ModelKind model = ModelKind::kPaper;
  Avoidance avoidance = Avoidance::kPriority;
  ControllerSpec controller;  // which controller decides, with its parameters (resolved)
  Mission mission;
  std::vector<UavSpec> uavs;  // in priority order by default: index 0 is the lead plane
  Priority priority;
  TerrainSpec terrain;
  std::optional<Heightmap> heightmap;  // loaded when terrain.kind == kHeightmap
  std::vector<Obstacle> obstacles;
  double separation_watch_m = 2000.0;  // pairs closer than this are measured in continuous time
  Expectations expect;
  std::optional<SweepSpec> sweep;

  std::size_t size() const { return uavs.size(); }
  std::int64_t ticks() const;  // number of ticks in duration_s
};

// Command-line overrides of scene values; each is validated as a flag (named in the message).
struct SceneOverrides {
  std::optional<double> dt_s = {};
  std::optional<double> duration_s = {};
  std::optional<std::string> model = {};
  std::optional<std::string> avoidance = {};
  std::optional<std::string> controller = {};
  std::optional<std::uint64_t> seed = {};
};

inline constexpr std::size_t kMaxUavs = 100000;
// Every position a scene gives (a UAV's start and target, a waypoint, an obstacle's centre), and
// every state Simulator::override_state sets, lies within kWorldExtent_m of the origin on each
// axis (within_world); kWithinWorld is the refusal's wording
inline constexpr double kWorldExtent_m = 1e8;
inline constexpr const char* kWithinWorld = "must lie within 1e8 m of the origin";
inline bool within_world(const Eigen::Vector3d& p) {
  return p.cwiseAbs().maxCoeff() <= kWorldExtent_m;
}
// a UAV's speed at its start (uavs[i].speed_mps; by default its airframe's speed_init_mps), or
// as Simulator::override_state sets it: the valid range (the model then brings it within the
// airframe's limits)
inline constexpr ParamSpec kStartSpeed{"speed_mps", "m/s", 0.0,   0.0,
                                       1e7,         true,  false, "the speed at the start"};

// Loads, resolves defaults and validates. Throws InputError on any problem.
Scene load_scene(const std::filesystem::path& file, const SceneOverrides& ov = {});
// The same from text in memory (`file` is used in messages and to resolve relative paths).
Scene parse_scene(const std::string& text, const std::filesystem::path& file,
                  const SceneOverrides& ov = {});
// Applies overrides to an already validated scene (used by sweeps and tests).
void apply_overrides(Scene& s, const SceneOverrides& ov);
// Re-checks invariants after a scene was changed in code (e.g. sweep jitter). Throws InputError.
void validate_scene(const Scene& s);

}  // namespace uavsim
