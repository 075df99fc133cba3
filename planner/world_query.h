// planner/world_query.h: the planner's only view of the world. The simulator answers it with
// Bullet (broadphase box queries and ray tests); tests answer it with simple fakes. No Bullet
// type crosses this interface.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace uavsim {

class WorldQuery {
 public:
  virtual ~WorldQuery() = default;
  // appends the scene indices of the UAVs whose collision spheres' bounds overlap [lo, hi]
  virtual void uavs_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                           std::vector<int>& out) const = 0;
  // appends the scene indices of the UAVs whose centres (at t) lie within r of c
  virtual void uavs_within(const Eigen::Vector3d& c, double r, std::vector<int>& out) const = 0;
  // appends the indices of the static obstacles whose bounds overlap [lo, hi]
  virtual void obstacles_in_box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
                                std::vector<int>& out) const = 0;
  // height of the terrain surface at p's (x, y), found even when p is below it, searching at
  // most max_drop_m below p; -infinity where there is no terrain (outside a heightmap)
  virtual double terrain_height_below(const Eigen::Vector3d& p, double max_drop_m) const = 0;
  // the highest terrain point anywhere: above it no terrain query is needed
  virtual double terrain_max_z() const = 0;
};

}  // namespace uavsim
