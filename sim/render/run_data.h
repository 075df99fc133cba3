// sim/render/run_data.h: reads a run directory (trajectory.csv + run_scene.json) into per-tick
// arrays. The renderer and the frame sequencer only see this; it has no link to the simulator's own
// Scene.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "planner/mission.h"

namespace uavsim::render {

// thrown for bad user input: a malformed run directory or an invalid option.
// what() names the file and line/key, or the flag and its valid range; the CLI prints it and
// exits 2.
class RenderInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// the simulator's phases, with the one name table the CSV writer uses
using uavsim::Phase;
using uavsim::phase_name;

// one row of trajectory.csv (inertial frame: x east, y north, z up; metres, radians)
struct UavSample {
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();
  double pitch_rad = 0, yaw_rad = 0, speed_mps = 0;
  double pitch_rate_rps = 0, yaw_rate_rps = 0;
  Eigen::Vector3d target_m = Eigen::Vector3d::Zero();
  Phase phase = Phase::kAssemble;
};

struct UavInfo {
  std::string id;
  std::size_t index = 0;
  std::string role;                    // "leader", "wingman" or "independent" (no formation)
  bool leader = false;                 // role == "leader"
  std::array<unsigned char, 3> rgb{};  // from "color" ("#rrggbb")
  double collision_radius_m = 0;       // > 0
  double speed_min_mps = 0, speed_max_mps = 0;
  double pitch_rate_max_rps = 0, yaw_rate_max_rps = 0, pitch_limit_rad = 0;
  Eigen::Vector3d start_m = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> target_m;
};

struct Obstacle {
  enum class Type { kSphere, kBox, kCylinder } type = Type::kSphere;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();        // cylinder: z unused
  double radius_m = 0;                                       // sphere, cylinder
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();  // box
  double z_min_m = 0, z_max_m = 0;                           // cylinder
};

// terrain: flat at ground_z_m, or a heightfield sampled on a W x H grid (row 0 = south edge here,
// i.e. already flipped from the PNG's north-up row order)
struct Terrain {
  bool heightmap = false;
  double ground_z_m = 0;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero(), size_m = Eigen::Vector2d::Zero();
  std::size_t w = 0, h = 0;
  std::vector<double> height_m;  // height_m[j * w + i] at x = x0 + i*sx/(w-1), y = y0 + j*sy/(h-1)
};

// a whole run, immutable after load_run_dir()
struct RunData {
  std::filesystem::path dir;
  std::string scene_name;
  double dt_s = 0;
  double duration_s = 0;
  std::vector<UavInfo> uavs;
  std::vector<Eigen::Vector3d> waypoints_m;
  std::optional<Eigen::Vector3d> disperse_point_m;
  Terrain terrain;
  std::vector<Obstacle> obstacles;

  // per tick: time and one sample per UAV (samples[tick * uav_count() + uav])
  std::vector<double> t_s;
  std::vector<UavSample> samples;

  std::size_t uav_count() const { return uavs.size(); }
  std::size_t tick_count() const { return t_s.size(); }
  const UavSample& at(std::size_t tick, std::size_t uav) const {
    return samples[tick * uavs.size() + uav];
  }
  double t_begin_s() const { return t_s.front(); }
  double t_end_s() const { return t_s.back(); }
};

// state of every UAV at time t_s, linearly interpolated between the two enclosing ticks
// (clamped to the run's span). Angles interpolate along the short way round; phase and target
// are taken from the earlier tick.
void sample_at(const RunData& run, double t_s, std::vector<UavSample>& out);

// reads DIR/trajectory.csv and DIR/run_scene.json (and the heightmap PNG it names).
// throws RenderInputError naming the file and the line or key on any malformed input.
RunData load_run_dir(const std::filesystem::path& dir);

}  // namespace uavsim::render
