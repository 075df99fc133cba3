// models/kinematics.h: the paper's direction-restricted fixed-wing model, eq. (1)-(6).
//
// State P = [x y z theta psi] (eq. 1) plus the velocity matrix V = [v_l v_theta v_psi] (eq. 3).
// Each tick the planner picks a trend f = (f_l, f_theta, f_psi), each in {-1, 0, 1} (eq. 5), and
// eq. (4) sets the velocities held over the tick:
//   v_l(t + dt)   = v_l(t) + f_l * a_l * dt   (clamped to [v_min, v_max]; ramps within the tick)
//   v_theta       = f_theta * a_theta          (the paper's a_theta is a rate, rad/s)
//   v_psi         = f_psi * a_psi
// Eq. (6) is then integrated exactly over the tick (see step()).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>

#include "models/airframe.h"
#include "models/demand.h"
#include "models/trig.h"

namespace uavsim {

// Kinematic state of one UAV in the inertial frame (x east, y north, z up).
// yaw_rad is measured from +x towards +y and kept in (-pi, pi]; pitch_rad is positive nose-up.
// pitch_rate_rps / yaw_rate_rps are the rates commanded for the tick that ends at this state.
struct KinState {
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  double speed_mps = 0.0;
  double pitch_rate_rps = 0.0;
  double yaw_rate_rps = 0.0;
};

// Trend matrix f of eq. (5): the diagonal (f_l, f_theta, f_psi), each -1, 0 or +1.
struct Trend {
  std::int8_t f_l = 0;
  std::int8_t f_pitch = 0;
  std::int8_t f_yaw = 0;
  friend bool operator==(const Trend&, const Trend&) = default;
};

// all 27 trend actions, (0,0,0) first, then in a fixed order: the planner's tie-break rule
const std::array<Trend, 27>& all_trends();

// unit vector along the nose: (cos theta cos psi, cos theta sin psi, sin theta), eq. (6)
// (inline: the tick, the planner and the route prediction take it many times a tick); the
// first form takes the pitch's cos and sin as given (read off its phasor e^{i theta})
inline Eigen::Vector3d heading_vector(double cos_pitch, double sin_pitch, double yaw_rad) {
  const std::complex<double> e = unit_phasor(yaw_rad);
  return {cos_pitch * e.real(), cos_pitch * e.imag(), sin_pitch};
}
inline Eigen::Vector3d heading_vector(double pitch_rad, double yaw_rad) {
  const std::complex<double> e = unit_phasor(pitch_rad);
  return heading_vector(e.real(), e.imag(), yaw_rad);
}

// wraps an angle to (-pi, pi]; inline for the common case, one turn out at most, where
// a -+ 2 pi is exact (Sterbenz) and so the remainder's own result, without its cost
double wrap_angle_far(double a_rad);
inline double wrap_angle(double a_rad) {
  constexpr double kPi = std::numbers::pi;
  if (a_rad > -kPi && a_rad <= kPi) return a_rad;
  if (a_rad > kPi && a_rad <= 3 * kPi) return a_rad - 2 * kPi;
  if (a_rad <= -kPi && a_rad > -3 * kPi) return a_rad + 2 * kPi;
  return wrap_angle_far(a_rad);
}

// Advances `s` by `dt_s` seconds with trend `f` held, integrating eq. (6) exactly:
// the rates are constant, v_l ramps at a_l until it meets its limit, and pitch stops at
// +-pitch_limit_rad. The tick splits at those two events into at most three pieces, each of
// which is integrated in closed form (three sin/cos pairs a piece; round-off only).
// Preconditions: dt_s > 0 and finite; s within the airframe's limits.
KinState step(const Airframe& a, const KinState& s, Trend f, double dt_s);

// The closed form of eq. (6) over one smooth piece (constant rates, constant acceleration):
//   F(w) = integral over [0, T] of (v0 + acc tau) e^{i w tau} d tau = v0 F0(w, T) + acc F1(w, T)
// speed_weight(v0, acc, w, T) returns F(w) as (re, im); piece_displacement integrates
// (v0 + acc tau) heading(theta0 + w_pitch tau, psi0 + w_yaw tau) over [0, T].
// It takes its power series for |w T| <= kSeriesMaxWT, the closed form beyond; in the series
// F(-w) is exactly F(w)'s conjugate (negating w negates the odd terms and nothing else).
inline constexpr double kSeriesMaxWT = 2.0;
std::complex<double> speed_weight(double v0, double acc, double w, double T);
Eigen::Vector3d piece_displacement(double v0, double acc, double theta0, double w_pitch,
                                   double psi0, double w_yaw, double T);

// commanded acceleration of trend f (eq. 4 row 1): a_up, 0 or -a_down for f_l = 1, 0, -1
inline double acceleration_of(const Airframe& a, Trend f) {
  UAVSIM_ASSERT(f.f_l >= -1 && f.f_l <= 1);  // a trend entry (commands are checked on entry)
  return f.f_l > 0 ? a.accel_up_mps2 : (f.f_l < 0 ? -a.accel_down_mps2 : 0.0);
}
// commanded rates of trend f (eq. 4 rows 2-3)
inline double pitch_rate_of(const Airframe& a, Trend f) { return f.f_pitch * a.pitch_rate_max_rps; }
inline double yaw_rate_of(const Airframe& a, Trend f) { return f.f_yaw * a.yaw_rate_max_rps; }

// true when trend f would act the same as a trend with fewer non-zero entries from state s
// (accelerating at v_max, braking at v_min, pitching further at the pitch limit).
inline bool trend_is_redundant(const Airframe& a, const KinState& s, Trend f) {
  if (f.f_l > 0 && s.speed_mps >= a.speed_max_mps) return true;
  if (f.f_l < 0 && s.speed_mps <= a.speed_min_mps) return true;
  if (f.f_pitch > 0 && s.pitch_rad >= a.pitch_limit_rad) return true;
  if (f.f_pitch < 0 && s.pitch_rad <= -a.pitch_limit_rad) return true;
  return false;
}

}  // namespace uavsim
