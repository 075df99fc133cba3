#include "models/pointmass.h"

#include <algorithm>
#include <cmath>

namespace uavsim {

Eigen::Vector3d clamp_velocity(const Airframe& a, const KinState& s, const Eigen::Vector3d& v_mps) {
  const double n = v_mps.norm();
  if (!(n > 1e-9)) {
    return std::clamp(s.speed_mps, a.speed_min_mps, a.speed_max_mps) *
           heading_vector(s.pitch_rad, s.yaw_rad);
  }
  return v_mps * (std::clamp(n, a.speed_min_mps, a.speed_max_mps) / n);
}

KinState step_pointmass(const Airframe& a, const KinState& s, const Eigen::Vector3d& v_mps,
                        double dt_s) {
  const Eigen::Vector3d v = clamp_velocity(a, s, v_mps);
  const double speed = v.norm();
  KinState out;
  out.pos_m = s.pos_m + v * dt_s;
  out.speed_mps = speed;
  out.pitch_rad = std::asin(std::clamp(v.z() / speed, -1.0, 1.0));
  const double horiz = std::hypot(v.x(), v.y());
  out.yaw_rad = horiz > 1e-9 * speed ? std::atan2(v.y(), v.x()) : s.yaw_rad;
  // effective rates: this is how the model breaks the fixed-wing limits
  out.pitch_rate_rps = (out.pitch_rad - s.pitch_rad) / dt_s;
  out.yaw_rate_rps = wrap_angle(out.yaw_rad - s.yaw_rad) / dt_s;
  return out;
}

}  // namespace uavsim
