#include "planner/guidance.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "models/trig.h"
#include "planner/geometry.h"

namespace uavsim {

namespace {

const GuidanceParams kDefaults{};

const Field<GuidanceParams> kFields[] = {
    {{"slot_gain_per_s", "1/s", kDefaults.slot_gain_per_s, 0, 100, true, false,
      "velocity per metre of slot error"},
     &GuidanceParams::slot_gain_per_s},
    {{"max_correction_mps", "m/s", kDefaults.max_correction_mps, 0, 1e9, true, false,
      "cap on the slot correction"},
     &GuidanceParams::max_correction_mps},
    {{"avoid_margin_m", "m", kDefaults.avoid_margin_m, 0, 1e9, false, false,
      "push away from a teammate inside r_i + r_j + margin ..."},
     &GuidanceParams::avoid_margin_m},
    {{"closing_margin_s", "s", kDefaults.closing_margin_s, 0, 60, false, false,
      "... plus this many seconds of the pair's closing speed"},
     &GuidanceParams::closing_margin_s},
    {{"avoid_gain", "", kDefaults.avoid_gain, 0, 100, false, false,
      "push = gain x speed x depth into the safety distance (0 disables avoidance)"},
     &GuidanceParams::avoid_gain},
    {{"terrain_clearance_m", "m", kDefaults.terrain_clearance_m, 0, 1e9, false, false,
      "climb when the ground straight below is closer than this"},
     &GuidanceParams::terrain_clearance_m},
    {{"loiter_gain", "", kDefaults.loiter_gain, 0, 100, true, false,
      "radial attraction onto an orbit"},
     &GuidanceParams::loiter_gain},
    {{"climb_gain_per_s", "1/s", kDefaults.climb_gain_per_s, 0, 100, true, false,
      "vertical attraction onto an orbit's altitude"},
     &GuidanceParams::climb_gain_per_s},
};

double sign_beyond(double err, double half_step) {
  return err > half_step ? 1.0 : (err < -half_step ? -1.0 : 0.0);
}

}  // namespace

std::span<const Field<GuidanceParams>> guidance_fields() { return kFields; }

std::string GuidanceParams::validate() const { return check_ranges(guidance_fields(), *this); }

double GuidanceController::interaction_radius_m(const KinState&, const Airframe& a) const {
  // no look-ahead: only who is inside the safety distance now
  return a.collision_radius_m + setup_.max_radius_m + p_.avoid_margin_m +
         p_.closing_margin_s * (a.speed_max_mps + setup_.max_speed_mps);
}

Trend GuidanceController::nearest_trend(const Airframe& a, const KinState& s,
                                        const Eigen::Vector3d& v_des, double dt) {
  const double horiz = hypot_fast(v_des.x(), v_des.y());
  const double yaw_des = horiz > 1e-9 ? std::atan2(v_des.y(), v_des.x()) : s.yaw_rad;
  const double pitch_des =
      std::clamp(std::atan2(v_des.z(), std::max(horiz, 1e-9)), -a.pitch_limit_rad, a.pitch_limit_rad);
  const double speed_des = std::clamp(v_des.norm(), a.speed_min_mps, a.speed_max_mps);
  // each entry to +-1 when the error exceeds half of what one tick of it changes (eq. 4)
  Trend f;
  f.f_yaw = static_cast<std::int8_t>(
      sign_beyond(wrap_angle(yaw_des - s.yaw_rad), 0.5 * a.yaw_rate_max_rps * dt));
  f.f_pitch = static_cast<std::int8_t>(
      sign_beyond(pitch_des - s.pitch_rad, 0.5 * a.pitch_rate_max_rps * dt));
  const double dv = speed_des - s.speed_mps;
  f.f_l = static_cast<std::int8_t>(dv > 0.5 * a.accel_up_mps2 * dt
                                       ? 1
                                       : (dv < -0.5 * a.accel_down_mps2 * dt ? -1 : 0));
  return f;
}

Decision GuidanceController::decide(const Observation& obs) {
  const Airframe& a = *obs.airframe;
  const KinState& s = *obs.state;
  const Target& tg = obs.target;
  // where the target is now
  const Eigen::Vector3d goal = tg.pos_m + tg.vel_mps * (obs.t_s - obs.target_time_s);

  Eigen::Vector3d v_des = Eigen::Vector3d::Zero();
  switch (tg.kind) {
    case Target::Kind::kSlot: {
      Eigen::Vector3d corr = p_.slot_gain_per_s * (goal - s.pos_m);
      const double n = corr.norm();
      if (n > p_.max_correction_mps) corr *= p_.max_correction_mps / n;
      v_des = tg.vel_mps + corr;
      break;
    }
    case Target::Kind::kVelocity:
      v_des = tg.vel_mps;
      break;
    case Target::Kind::kArea: {
      const Eigen::Vector3d d = goal - s.pos_m;
      v_des = d.norm() > 1e-6 ? Eigen::Vector3d(tg.speed_mps * d.normalized())
                              : Eigen::Vector3d(tg.speed_mps * heading_vector(s.pitch_rad, s.yaw_rad));
      break;
    }
    case Target::Kind::kLoiter:
      v_des = orbit_velocity(goal, tg.radius_m, tg.speed_mps, s.pos_m, p_.loiter_gain,
                             p_.climb_gain_per_s);
      break;
  }

  // reactive avoidance: away from every teammate inside its safety distance now
  bool avoiding = false;
  const Eigen::Vector3d v_now = s.speed_mps * heading_vector(s.pitch_rad, s.yaw_rad);
  const double speed_ref = std::max(s.speed_mps, a.speed_min_mps);
  for (const Teammate& tm : obs.teammates) {
    if (!tm.avoid || p_.avoid_gain <= 0) continue;
    const KinState& sj = *tm.state;
    const Eigen::Vector3d rel = s.pos_m - sj.pos_m;
    const double d = rel.norm();
    const double closing =
        std::max(0.0, -rel.dot(v_now - sj.speed_mps * heading_vector(sj.pitch_rad, sj.yaw_rad)) /
                          std::max(d, 1e-9));
    const double d_safe = a.collision_radius_m + tm.airframe->collision_radius_m +
                          p_.avoid_margin_m + p_.closing_margin_s * closing;
    if (d >= d_safe) continue;
    // a teammate exactly on top: push sideways (to the right of the own heading)
    const Eigen::Vector3d away =
        d > 1e-6 ? Eigen::Vector3d(rel / d)
                 : Eigen::Vector3d(model_sin(s.yaw_rad), -model_cos(s.yaw_rad), 0.0);
    v_des += p_.avoid_gain * speed_ref * ((d_safe - d) / d_safe) * away;
    avoiding = true;
  }
  // terrain straight below
  if (obs.world && p_.terrain_clearance_m > 0) {
    const double h = obs.world->terrain_height_below(s.pos_m, std::numeric_limits<double>::infinity());
    if (std::isfinite(h)) {
      const double agl = s.pos_m.z() - h;
      if (agl < p_.terrain_clearance_m) {
        v_des.z() += speed_ref * std::min(1.0, (p_.terrain_clearance_m - agl) / p_.terrain_clearance_m);
        avoiding = true;
      }
    }
  }

  Decision d;
  d.avoiding = avoiding;
  if (obs.model == ModelKind::kPaper)
    d.command.f = nearest_trend(a, s, v_des, obs.dt_s);
  else
    d.command.vel_mps = v_des;
  return d;
}

}  // namespace uavsim
