// models/pointmass.h: the "traditional" point-mass model of the paper's Figure 5.
//
// The planner chooses a velocity vector freely each tick, bounded only in magnitude by
// [v_min, v_max]: the UAV can turn through any angle at once. Pitch and yaw are read off the
// velocity so that the same state, CSV and metrics serve both models; the recorded rates are the
// effective ones (attitude change over the tick / dt), which is what exposes this model's
// violations of the fixed-wing limits.
#pragma once

#include <Eigen/Core>

#include "models/airframe.h"
#include "models/kinematics.h"

namespace uavsim {

// velocity command clamped to the speed range (a zero command keeps the current heading)
Eigen::Vector3d clamp_velocity(const Airframe& a, const KinState& s, const Eigen::Vector3d& v_mps);

// Advances `s` by dt_s with velocity `v_mps` (clamped) held: straight-line motion.
// The result's pitch_rate_rps / yaw_rate_rps are the effective rates over the tick.
KinState step_pointmass(const Airframe& a, const KinState& s, const Eigen::Vector3d& v_mps,
                        double dt_s);

}  // namespace uavsim
