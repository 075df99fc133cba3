// planner/geometry.h: small geometric helpers shared by the planner and the simulator.
#pragma once

#include <Eigen/Core>
#include <algorithm>

namespace uavsim {

// Closest approach of two points moving linearly over one interval: a from a0 to a1 and b from
// b0 to b1. Returns the minimum distance and, in *s_out (if given), the interval fraction
// s in [0, 1] at which it occurs (the earliest one on ties).
double closest_approach(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                        const Eigen::Vector3d& b0, const Eigen::Vector3d& b1,
                        double* s_out = nullptr);

// The same, squared, without the square root (for comparisons against a threshold). Inline:
// the planner's repulsion calls it per candidate, teammate and segment.
inline double closest_approach_sq(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                                  const Eigen::Vector3d& b0, const Eigen::Vector3d& b1) {
  const Eigen::Vector3d d0 = a0 - b0;
  const Eigen::Vector3d dd = (a1 - b1) - d0;
  const double dd2 = dd.squaredNorm();
  double s = 0.0;
  if (dd2 > 0) s = std::clamp(-d0.dot(dd) / dd2, 0.0, 1.0);
  return (d0 + s * dd).squaredNorm();
}

// distance from point p to the segment [a, b] (inline: the planner's neighbour bounds)
inline double point_segment_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

// A static obstacle: sphere, axis-aligned box or vertical cylinder, in the inertial frame.
struct Obstacle {
  enum class Type { kSphere, kBox, kCylinder };
  Type type = Type::kSphere;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();        // cylinder: only x, y are used
  double radius_m = 0.0;                                     // sphere, cylinder
  Eigen::Vector3d half_extents_m = Eigen::Vector3d::Zero();  // box
  double z_min_m = 0.0, z_max_m = 0.0;                       // cylinder

  // axis-aligned bounds
  Eigen::Vector3d lo() const;
  Eigen::Vector3d hi() const;
};

// Euclidean distance from p to the obstacle's surface; negative inside (exact for all three).
double signed_distance(const Obstacle& o, const Eigen::Vector3d& p);

}  // namespace uavsim
