#include "models/airframe.h"

#include <numbers>

namespace uavsim {

namespace {

constexpr double kBig = 1e7;
constexpr double kTwoPi = 2 * std::numbers::pi;
const Airframe kTable1{};

const Field<Airframe> kFields[] = {
    {{"collision_radius_m", "m", kTable1.collision_radius_m, 0, 1e5, true, false,
      "R_o: a separation below r_i + r_j is a collision"},
     &Airframe::collision_radius_m},
    {{"speed_init_mps", "m/s", kTable1.speed_init_mps, 0, kBig, true, false,
      "initial speed v_l; within [speed_min_mps, speed_max_mps]"},
     &Airframe::speed_init_mps},
    {{"speed_min_mps", "m/s", kTable1.speed_min_mps, 0, kBig, true, false,
      "lower bound of v_l (a fixed-wing cannot stop)"},
     &Airframe::speed_min_mps},
    {{"speed_max_mps", "m/s", kTable1.speed_max_mps, 0, kBig, true, false,
      "upper bound of v_l; >= speed_min_mps"},
     &Airframe::speed_max_mps},
    {{"accel_up_mps2", "m/s^2", kTable1.accel_up_mps2, 0, kBig, true, false,
      "a_l for f_l = +1 (eq. 4)"},
     &Airframe::accel_up_mps2},
    {{"accel_down_mps2", "m/s^2", kTable1.accel_down_mps2, 0, kBig, true, false,
      "|a_l| for f_l = -1 (eq. 4)"},
     &Airframe::accel_down_mps2},
    {{"pitch_rate_max_rps", "rad/s", kTable1.pitch_rate_max_rps, 0, kTwoPi, true, false,
      "a_theta: |pitch rate| for f_pitch = +-1"},
     &Airframe::pitch_rate_max_rps},
    {{"yaw_rate_max_rps", "rad/s", kTable1.yaw_rate_max_rps, 0, kTwoPi, true, false,
      "a_psi: |yaw rate| for f_yaw = +-1"},
     &Airframe::yaw_rate_max_rps},
    {{"pitch_limit_rad", "rad", kTable1.pitch_limit_rad, 0, std::numbers::pi / 2, true, true,
      "|pitch| limit: the paper allows +-pi/2, where eq. (6) is singular; 45 degrees is ours"},
     &Airframe::pitch_limit_rad},
};

}  // namespace

std::span<const Field<Airframe>> airframe_fields() { return kFields; }

std::string Airframe::validate() const {
  if (std::string e = check_ranges(airframe_fields(), *this); !e.empty()) return e;
  if (speed_max_mps < speed_min_mps) return "speed_max_mps: must be >= speed_min_mps";
  if (speed_init_mps < speed_min_mps || speed_init_mps > speed_max_mps)
    return "speed_init_mps: must lie within [speed_min_mps, speed_max_mps]";
  return {};
}

}  // namespace uavsim
