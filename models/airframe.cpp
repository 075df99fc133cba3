#include "models/airframe.h"

#include <cmath>
#include <numbers>

namespace uavsim {

std::string Airframe::validate() const {
  const struct {
    const char* name;
    double value;
  } all[] = {{"collision_radius_m", collision_radius_m}, {"speed_init_mps", speed_init_mps},
             {"speed_min_mps", speed_min_mps},           {"speed_max_mps", speed_max_mps},
             {"accel_up_mps2", accel_up_mps2},           {"accel_down_mps2", accel_down_mps2},
             {"pitch_rate_max_rps", pitch_rate_max_rps}, {"yaw_rate_max_rps", yaw_rate_max_rps},
             {"pitch_limit_rad", pitch_limit_rad}};
  for (const auto& f : all) {
    if (!std::isfinite(f.value)) return std::string(f.name) + ": must be a finite number";
    if (f.value <= 0) return std::string(f.name) + ": must be greater than 0";
  }
  if (speed_max_mps < speed_min_mps) return "speed_max_mps: must be >= speed_min_mps";
  if (speed_init_mps < speed_min_mps || speed_init_mps > speed_max_mps)
    return "speed_init_mps: must lie within [speed_min_mps, speed_max_mps]";
  if (pitch_limit_rad >= std::numbers::pi / 2)
    return "pitch_limit_rad: must be below pi/2 (1.5707963...); eq. (6) is singular at +-pi/2";
  if (pitch_rate_max_rps > 2 * std::numbers::pi) return "pitch_rate_max_rps: must be <= 2*pi";
  if (yaw_rate_max_rps > 2 * std::numbers::pi) return "yaw_rate_max_rps: must be <= 2*pi";
  return {};
}

}  // namespace uavsim
