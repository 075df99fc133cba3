#include "planner/geometry.h"

#include <algorithm>
#include <cmath>

namespace uavsim {

double closest_approach(const Eigen::Vector3d& a0, const Eigen::Vector3d& a1,
                        const Eigen::Vector3d& b0, const Eigen::Vector3d& b1, double* s_out) {
  // relative motion d(s) = d0 + s (d1 - d0); minimise |d(s)| over s in [0, 1]
  const Eigen::Vector3d d0 = a0 - b0;
  const Eigen::Vector3d dd = (a1 - b1) - d0;
  const double dd2 = dd.squaredNorm();
  double s = 0.0;
  if (dd2 > 0) s = std::clamp(-d0.dot(dd) / dd2, 0.0, 1.0);
  if (s_out) *s_out = s;
  return (d0 + s * dd).norm();
}

Eigen::Vector3d Obstacle::lo() const {
  switch (type) {
    case Type::kSphere:
      return center_m.array() - radius_m;
    case Type::kBox:
      return center_m - half_extents_m;
    case Type::kCylinder:
      return {center_m.x() - radius_m, center_m.y() - radius_m, z_min_m};
  }
  return center_m;
}

Eigen::Vector3d Obstacle::hi() const {
  switch (type) {
    case Type::kSphere:
      return center_m.array() + radius_m;
    case Type::kBox:
      return center_m + half_extents_m;
    case Type::kCylinder:
      return {center_m.x() + radius_m, center_m.y() + radius_m, z_max_m};
  }
  return center_m;
}

double signed_distance(const Obstacle& o, const Eigen::Vector3d& p) {
  switch (o.type) {
    case Obstacle::Type::kSphere:
      return (p - o.center_m).norm() - o.radius_m;
    case Obstacle::Type::kBox: {
      const Eigen::Vector3d q = (p - o.center_m).cwiseAbs() - o.half_extents_m;
      const double outside = q.cwiseMax(0.0).norm();
      const double inside = std::min(q.maxCoeff(), 0.0);
      return outside + inside;
    }
    case Obstacle::Type::kCylinder: {
      // a 2-d box in (radial, vertical)
      const double r = hypot_fast(p.x() - o.center_m.x(), p.y() - o.center_m.y()) - o.radius_m;
      const double zc = 0.5 * (o.z_min_m + o.z_max_m);
      const double zh = 0.5 * (o.z_max_m - o.z_min_m);
      const double z = std::abs(p.z() - zc) - zh;
      const double outside = hypot_fast(std::max(r, 0.0), std::max(z, 0.0));
      return outside + std::min(std::max(r, z), 0.0);
    }
  }
  return 0.0;
}

}  // namespace uavsim
