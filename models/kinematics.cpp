#include "models/kinematics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace uavsim {

const std::array<Trend, 27>& all_trends() {
  static const std::array<Trend, 27> kTrends = [] {
    std::array<Trend, 27> t{};
    constexpr std::int8_t order[3] = {0, 1, -1};
    std::size_t n = 0;
    for (auto fl : order)
      for (auto fp : order)
        for (auto fy : order) t[n++] = Trend{fl, fp, fy};
    return t;
  }();
  return kTrends;
}

Eigen::Vector3d heading_vector(double pitch_rad, double yaw_rad) {
  const double cp = std::cos(pitch_rad);
  return {cp * std::cos(yaw_rad), cp * std::sin(yaw_rad), std::sin(pitch_rad)};
}

double wrap_angle(double a_rad) {
  constexpr double kPi = std::numbers::pi;
  double w = std::remainder(a_rad, 2 * kPi);  // in [-pi, pi]
  if (w <= -kPi) w += 2 * kPi;
  return w;
}

namespace {

// 8-point Gauss-Legendre on [-1, 1]
constexpr double kGlX[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267,
                            0.9602898564975363};
constexpr double kGlW[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745,
                            0.1012285362903763};

// displacement over one smooth piece: integral of (v0 + acc tau) * heading(theta0 + wt tau,
// psi0 + wp tau) for tau in [0, T]   (eq. 6)
Eigen::Vector3d integrate_piece(double v0, double acc, double theta0, double wt, double psi0,
                                double wp, double T) {
  const double h = 0.5 * T;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < 4; ++i) {
    for (int sgn = -1; sgn <= 1; sgn += 2) {
      const double tau = h + sgn * h * kGlX[i];
      const double v = v0 + acc * tau;
      sum += kGlW[i] * v * heading_vector(theta0 + wt * tau, psi0 + wp * tau);
    }
  }
  return h * sum;
}

}  // namespace

KinState step(const Airframe& a, const KinState& s, Trend f, double dt_s) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double w_pitch = pitch_rate_of(a, f);  // eq. (4), v_theta
  const double w_yaw = yaw_rate_of(a, f);      // eq. (4), v_psi
  const double acc = f.f_l > 0 ? a.accel_up_mps2 : (f.f_l < 0 ? -a.accel_down_mps2 : 0.0);
  const double lim = a.pitch_limit_rad;

  // the tick splits where v_l meets its bound and where pitch meets its limit
  double t_speed = kInf;
  if (acc > 0) t_speed = std::max(0.0, (a.speed_max_mps - s.speed_mps) / acc);
  if (acc < 0) t_speed = std::max(0.0, (a.speed_min_mps - s.speed_mps) / acc);
  double t_pitch = kInf;
  if (w_pitch > 0) t_pitch = std::max(0.0, (lim - s.pitch_rad) / w_pitch);
  if (w_pitch < 0) t_pitch = std::max(0.0, (-lim - s.pitch_rad) / w_pitch);

  double cuts[4] = {0.0, std::min(t_speed, dt_s), std::min(t_pitch, dt_s), dt_s};
  if (cuts[1] > cuts[2]) std::swap(cuts[1], cuts[2]);

  Eigen::Vector3d disp = Eigen::Vector3d::Zero();
  double v = s.speed_mps;
  double theta = std::clamp(s.pitch_rad, -lim, lim);
  double psi = s.yaw_rad;
  for (int k = 0; k < 3; ++k) {
    const double T = cuts[k + 1] - cuts[k];
    if (!(T > 0)) continue;
    const double acc_k = cuts[k] < t_speed ? acc : 0.0;
    const double wt_k = cuts[k] < t_pitch ? w_pitch : 0.0;
    disp += integrate_piece(v, acc_k, theta, wt_k, psi, w_yaw, T);
    v += acc_k * T;
    theta += wt_k * T;
    psi += w_yaw * T;
  }

  KinState out;
  out.pos_m = s.pos_m + disp;
  out.speed_mps = std::clamp(v, a.speed_min_mps, a.speed_max_mps);
  out.pitch_rad = std::clamp(theta, -lim, lim);
  out.yaw_rad = wrap_angle(psi);
  out.pitch_rate_rps = w_pitch;
  out.yaw_rate_rps = w_yaw;
  return out;
}

bool trend_is_redundant(const Airframe& a, const KinState& s, Trend f) {
  if (f.f_l > 0 && s.speed_mps >= a.speed_max_mps) return true;
  if (f.f_l < 0 && s.speed_mps <= a.speed_min_mps) return true;
  if (f.f_pitch > 0 && s.pitch_rad >= a.pitch_limit_rad) return true;
  if (f.f_pitch < 0 && s.pitch_rad <= -a.pitch_limit_rad) return true;
  return false;
}

}  // namespace uavsim
