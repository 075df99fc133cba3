// models/airframe.h: performance limits of one fixed-wing UAV (paper Table 1).
#pragma once

#include <numbers>
#include <span>
#include <string>

#include "models/params.h"

namespace uavsim {

// Airframe limits. Defaults are the paper's Table 1; every field can be overridden per scene and
// per UAV. The table airframe_fields() gives each field's key, unit, range and meaning: the scene
// reader, run_scene.json and scenes/README.md all follow it.
struct Airframe {
  double collision_radius_m = 50.0;  // R_o: a separation below r_i + r_j is a collision
  double speed_init_mps = 100.0;     // initial v_l
  double speed_min_mps = 100.0;      // v_l lower bound (> 0, assumption 3 of section 3.2)
  double speed_max_mps = 300.0;      // v_l upper bound
  double accel_up_mps2 = 10.0;       // a_l when f_l > 0
  double accel_down_mps2 = 40.0;     // |a_l| when f_l < 0
  double pitch_rate_max_rps = std::numbers::pi / 6;  // a_theta: |v_theta| for f_theta = +-1
  double yaw_rate_max_rps = std::numbers::pi / 6;    // a_psi: |v_psi| for f_psi = +-1
  // the paper allows -pi/2..pi/2, where eq. (6) is singular; a real airframe climbs and dives
  // less steeply. Not in Table 1, so this default (45 degrees) is ours.
  double pitch_limit_rad = std::numbers::pi / 4;

  // empty when valid, else "<field>: <what is valid>" for the first bad field (ranges from the
  // table, then the cross-field rules)
  std::string validate() const;
};

// the fields of Airframe, in the order scene files and run_scene.json list them
std::span<const Field<Airframe>> airframe_fields();

}  // namespace uavsim
