// sim/world.h: the Bullet collision world (double precision): one sphere of radius R_o per UAV,
// moved kinematically each tick, the terrain (a heightfield or a flat ground plane) and the
// static obstacles. It answers the planner's WorldQuery with broadphase box queries and ray
// tests, and reports contacts and continuous sweeps after every tick.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "planner/world_query.h"
#include "sim/scene.h"

namespace uavsim {

// One tick's contacts, found by Bullet.
struct ContactReport {
  std::vector<std::pair<int, int>> uav_pairs;  // i < j, spheres touching at the tick's end
  std::vector<int> terrain;                    // UAVs whose sphere touched terrain during the tick
  std::vector<std::pair<int, int>> obstacles;  // (uav, obstacle) touching during the tick
  void clear() {
    uav_pairs.clear();
    terrain.clear();
    obstacles.clear();
  }
};

class BulletWorld final : public WorldQuery {
 public:
  explicit BulletWorld(const Scene& scene);
  ~BulletWorld() override;
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  // Moves every UAV sphere to its new pose and refreshes its broadphase bounds to cover the
  // whole tick's motion (from `before` to `after`): setWorldTransform alone does not.
  void sync(std::span<const KinState> before, std::span<const KinState> after);

  // Narrowphase at the new poses (UAV-UAV, UAV-terrain, UAV-obstacle), plus a sphere sweep of
  // each UAV's tick against terrain and obstacles so a fast pass is not missed.
  void detect(std::span<const KinState> before, std::span<const KinState> after,
              ContactReport& out);

  // Pairs (i < j) whose swept spheres come within `watch_m` of each other this tick (broadphase).
  void pairs_within(double watch_m, std::vector<std::pair<int, int>>& out) const;

  // vertical distance from p to the terrain surface (ray test; negative below it); +inf where
  // there is no terrain (outside a heightmap)
  double height_above_terrain(const Eigen::Vector3d& p) const;

  // WorldQuery
  void uavs_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                   std::vector<int>& out) const override;
  void obstacles_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                        std::vector<int>& out) const override;
  double terrain_height_below(const Eigen::Vector3d& p, double max_drop_m) const override;
  double terrain_max_z() const override { return terrain_max_z_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  double terrain_max_z_ = 0.0;
  double terrain_min_z_ = 0.0;
};

}  // namespace uavsim
