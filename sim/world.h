// sim/world.h: the collision world. Bullet (double precision) holds one sphere of radius R_o per
// UAV, the terrain (a heightfield or a flat ground plane) and the static obstacles, and finds
// every contact of a UAV with terrain or an obstacle (narrowphase at the tick's end, plus a sphere
// sweep over the tick so a fast pass is not missed). UAV-UAV proximity goes through a uniform
// grid of the UAVs' swept bounds (sim/spatial_grid.h); UAV-UAV contact is the tick loop's
// continuous-time closest approach, which is stricter than a discrete sphere test.
//
// The planner's WorldQuery is answered without Bullet, so any number of threads may ask at once:
// teammates from the grid, obstacles from their bounds, terrain heights from the heightmap's own
// triangles (Heightmap::height_at, the two triangles per cell Bullet's heightfield uses).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>
#include <utility>
#include <vector>

#include "planner/ranges.h"
#include "planner/world_query.h"
#include "sim/scene.h"
#include "sim/spatial_grid.h"

namespace uavsim {

// One tick's contacts with static geometry, found by Bullet.
struct ContactReport {
  std::vector<int> terrain;                    // UAVs whose sphere touched terrain during the tick
  std::vector<std::pair<int, int>> obstacles;  // (uav, obstacle) touching during the tick
  void clear() {
    terrain.clear();
    obstacles.clear();
  }
};

class BulletWorld final : public WorldQuery {
 public:
  // cell_m: the neighbour grid's cell (about the distance neighbour queries reach)
  BulletWorld(const Scene& scene, double cell_m);
  ~BulletWorld() override;
  BulletWorld(const BulletWorld&) = delete;
  BulletWorld& operator=(const BulletWorld&) = delete;

  // Moves every UAV sphere to its new pose and sets its swept bounds to the whole tick's motion
  // (from `before` to `after`), then rebuilds the neighbour grid from them.
  // (`run`: the per-UAV part by ranges, perhaps on several threads; sim/stages.h block_runner)
  void sync(std::span<const KinState> before, std::span<const KinState> after,
            const RangeRunner& run = {});

  // Contacts of every UAV that comes near terrain or an obstacle this tick: narrowphase at the new
  // pose and a sphere sweep from `before` to `after`.
  void detect(std::span<const KinState> before, std::span<const KinState> after,
              ContactReport& out);

  // Pairs (i < j) whose swept bounds come within `watch_m` of each other per axis, sorted.
  void pairs_within(double watch_m, std::vector<std::pair<int, int>>& out) const;
  // pairs_within's pairs whose first is UAV i, in order, appended to `out`; `scratch` is the
  // caller's (so that UAVs can be taken on several threads at once)
  void pairs_of(int i, double watch_m, std::vector<int>& scratch,
                std::vector<std::pair<int, int>>& out) const;
  // UAV i's swept bounds (of the last sync), and the box pairs_of(i, watch_m) looks in: a UAV
  // j is paired with i when SpatialGrid::overlaps(swept_lo(j), swept_hi(j), qlo, qhi)
  const Eigen::Vector3d& swept_lo(int i) const;
  const Eigen::Vector3d& swept_hi(int i) const;
  void watch_box(int i, double watch_m, Eigen::Vector3d& qlo, Eigen::Vector3d& qhi) const;

  // vertical distance from p to the terrain surface (negative below it); +inf where there is no
  // terrain (outside a heightmap)
  double height_above_terrain(const Eigen::Vector3d& p) const;

  // WorldQuery (thread-safe)
  void uavs_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                   std::vector<int>& out) const override;
  // by the positions of the last sync()
  void uavs_within(const Eigen::Vector3d& c, double r, std::vector<int>& out) const override;
  void obstacles_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                        std::vector<int>& out) const override;
  double terrain_height_below(const Eigen::Vector3d& p, double max_drop_m) const override;
  double terrain_max_z() const override { return terrain_max_z_; }

 private:
  bool near_static(std::size_t i) const;  // UAV i's swept bounds reach terrain or an obstacle's
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const Heightmap* heightmap_ = nullptr;  // the scene's (the scene outlives the world)
  double ground_z_m_ = 0.0;
  double terrain_max_z_ = 0.0;
  double terrain_min_z_ = 0.0;
  std::vector<Eigen::Vector3d> obstacle_lo_, obstacle_hi_;
  SpatialGrid grid_;
  double cell_m_ = 2000.0;
};

}  // namespace uavsim
