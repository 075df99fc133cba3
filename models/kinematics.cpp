#include "models/kinematics.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <limits>

#include "models/demand.h"
#include "models/lanes.h"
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

// wrap_angle beyond one turn out (models/kinematics.h has the common case)
double wrap_angle_far(double a_rad) {
  constexpr double kPi = std::numbers::pi;
  double w = std::remainder(a_rad, 2 * kPi);  // in [-pi, pi]
  if (w <= -kPi) w += 2 * kPi;
  return w;
}

namespace {

// speed_weight's power series, four of them: with u = -x^2 (x = w T),
//   F0 = sum (ix)^n / (n! (n+1)) = P0(u) + i x P1(u),  F1 = sum (ix)^n / (n! (n+2)) = P2(u) + i x P3(u),
// where coefficient k of P0..P3 is 1/((2k)! (2k+1)), 1/((2k+1)! (2k+2)), 1/((2k)! (2k+2)) and
// 1/((2k+1)! (2k+3)). Twelve terms each: for |x| <= kSeriesMaxWT (|u| <= 4) the first term left
// out is below 1.1e-18, against sums of at least 0.29. The four are evaluated side by side, one
// in each lane, by Estrin's scheme (pairs, then powers u^2, u^4, u^8: a chain of five dependent
// products and sums where Horner's would be twelve). Only x^2 enters the P's, so F(-w) is
// exactly F(w)'s conjugate.
constexpr std::size_t kSeriesTerms = 12;
struct alignas(32) SeriesCoefficients {
  double c[kSeriesTerms][4];
};
constexpr SeriesCoefficients kSeries = [] {
  SeriesCoefficients t{};
  long double even = 1;  // (2k)!
  for (std::size_t k = 0; k < kSeriesTerms; ++k) {
    const auto n = static_cast<long double>(2 * k);
    if (k > 0) even *= (n - 1) * n;
    const long double odd = even * (n + 1);  // (2k+1)!
    t.c[k][0] = static_cast<double>(1.0L / (even * (n + 1)));
    t.c[k][1] = static_cast<double>(1.0L / (odd * (n + 2)));
    t.c[k][2] = static_cast<double>(1.0L / (even * (n + 2)));
    t.c[k][3] = static_cast<double>(1.0L / (odd * (n + 3)));
  }
  return t;
}();
static_assert(kSeriesTerms == 12, "series_lanes below is written for twelve terms");

// sum of c[k] u^k, k < 12 (each lane alone: the same bits in a vector as in a double)
template <class V>
V estrin(const V* c, V u) {
  using lanes::vadd, lanes::vmul;
  const V u2 = vmul(u, u), u4 = vmul(u2, u2), u8 = vmul(u4, u4);
  auto pair = [&](std::size_t k) { return vadd(c[k], vmul(c[k + 1], u)); };
  const V f0 = vadd(pair(0), vmul(u2, pair(2)));
  const V f1 = vadd(pair(4), vmul(u2, pair(6)));
  const V f2 = vadd(pair(8), vmul(u2, pair(10)));
  return vadd(vadd(f0, vmul(u4, f1)), vmul(u8, f2));
}

// P0(u) .. P3(u) into p
void series_lanes(double u, double* p) {
#if defined(__AVX__)
  __m256d c[kSeriesTerms];
  for (std::size_t k = 0; k < kSeriesTerms; ++k) c[k] = lanes::vload<__m256d>(kSeries.c[k]);
  lanes::vstore(p, estrin(c, lanes::splat<__m256d>(u)));
#else
  for (std::size_t j = 0; j < 4; ++j) {
    double c[kSeriesTerms];
    for (std::size_t k = 0; k < kSeriesTerms; ++k) c[k] = kSeries.c[k][j];
    p[j] = estrin(c, u);
  }
#endif
}

}  // namespace

// F(w) = integral over [0, T] of (v0 + acc tau) e^{i w tau} d tau, the speed profile's weight on
// a heading turning at w. For |w T| <= 2 its power series (no cancellation, no trigonometry;
// series_lanes above); beyond, the closed form
// v0 (e^{iwT} - 1)/(iw) + acc (T e^{iwT}/(iw) + (e^{iwT} - 1)/w^2).
std::complex<double> speed_weight(double v0, double acc, double w, double T) {
  const double x = w * T;
  if (std::abs(x) <= kSeriesMaxWT) {
    alignas(32) double p[4];
    series_lanes(-(x * x), p);
    const double a0 = v0 * T, a1 = acc * T * T;
    return {a0 * p[0] + a1 * p[2], a0 * (x * p[1]) + a1 * (x * p[3])};
  }
  const std::complex<double> e = unit_phasor(x), iw(0.0, w);
  return v0 * (e - 1.0) / iw + acc * (T * e / iw + (e - 1.0) / (w * w));
}

namespace {

// displacement over one smooth piece: integral of (v0 + acc tau) * heading(theta0 + wt tau,
// psi0 + wp tau) for tau in [0, T]   (eq. 6), in closed form. With
// cos(th)cos(ps) = (cos(th+ps) + cos(th-ps))/2, cos(th)sin(ps) = (sin(th+ps) - sin(th-ps))/2:
//   x = Re(e^{i(th0+ps0)} F(wt+wp) + e^{i(th0-ps0)} F(wt-wp)) / 2
//   y = Im(e^{i(th0+ps0)} F(wt+wp) - e^{i(th0-ps0)} F(wt-wp)) / 2
//   z = Im(e^{i th0} F(wt))
Eigen::Vector3d integrate_piece(double v0, double acc, double theta0, double wt, double psi0,
                                double wp, double T) {
  // flying straight on (wp = 0) the three weights are one: computed once (the same inputs give
  // the same bits)
  const std::complex<double> f_sum = speed_weight(v0, acc, wt + wp, T);
  // level (wt = 0), F(-wp) is F(wp)'s conjugate: in the power series, exactly (negating x
  // negates the odd terms and nothing else), so it is taken from F(wp) there
  const std::complex<double> f_diff =
      wp == 0 ? f_sum
              : (wt == 0 && std::abs(wp * T) <= kSeriesMaxWT ? std::conj(f_sum)
                                                    : speed_weight(v0, acc, wt - wp, T));
  const std::complex<double> f_vert = wp == 0 ? f_sum : speed_weight(v0, acc, wt, T);
  const std::complex<double> sum = unit_phasor(theta0 + psi0) * f_sum;
  const std::complex<double> diff = unit_phasor(theta0 - psi0) * f_diff;
  const std::complex<double> vert = unit_phasor(theta0) * f_vert;
  return {0.5 * (sum.real() + diff.real()), 0.5 * (sum.imag() - diff.imag()), vert.imag()};
}

}  // namespace

Eigen::Vector3d piece_displacement(double v0, double acc, double theta0, double w_pitch,
                                   double psi0, double w_yaw, double T) {
  return integrate_piece(v0, acc, theta0, w_pitch, psi0, w_yaw, T);
}

KinState step(const Airframe& a, const KinState& s, Trend f, double dt_s) {
  // the documented precondition, checked in debug builds only: this is the planner's inner loop
  // (model_step, its public door, checks it always)
  UAVSIM_ASSERT(dt_s > 0 && std::isfinite(dt_s));
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const double w_pitch = pitch_rate_of(a, f);  // eq. (4), v_theta
  const double w_yaw = yaw_rate_of(a, f);      // eq. (4), v_psi
  const double acc = acceleration_of(a, f);     // eq. (4), a_l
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

}  // namespace uavsim
