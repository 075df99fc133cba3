#include "models/primitives.h"

#include <algorithm>
#include <cmath>

#include "models/demand.h"
#include "models/lanes.h"
#include "models/trig.h"

namespace uavsim {

#if defined(__SSE2__)
namespace {
// the real and imaginary parts of the three attitude phasors, each in every lane
template <class V>
struct PhasorLanes {
  V pr, pi, mr, mi, zr, zi;
};
template <class V>
PhasorLanes<V> phasor_lanes(const PrimitiveTable::Phasors& ph) {
  using lanes::splat;
  return {splat<V>(ph.plus.real()),  splat<V>(ph.plus.imag()),  splat<V>(ph.minus.real()),
          splat<V>(ph.minus.imag()), splat<V>(ph.pitch.real()), splat<V>(ph.pitch.imag())};
}
}  // namespace
#endif

PrimitiveTable::Table PrimitiveTable::make(const Airframe& a, double T) {
  Table t{};
  for (int fp = -1; fp <= 1; ++fp) {
    for (int fy = -1; fy <= 1; ++fy) {
      const double wt = fp * a.pitch_rate_max_rps, wy = fy * a.yaw_rate_max_rps;
      const double w[3] = {wt + wy, wt - wy, wt};
      Interval& iv = t[fp + 1][fy + 1];
      for (int k = 0; k < 3; ++k) {
        iv.f0[k] = speed_weight(1.0, 0.0, w[k], T);
        iv.f1[k] = speed_weight(0.0, 1.0, w[k], T);
        iv.rot[k] = unit_phasor(w[k] * T);
      }
    }
  }
  return t;
}

PrimitiveTable::PrimitiveTable(const Airframe& a, double sample_dt_s, double tick_dt_s)
    : a_(a), limit_ph_(unit_phasor(a.pitch_limit_rad)), sample_dt_s_(sample_dt_s),
      tick_dt_s_(tick_dt_s) {
  UAVSIM_DEMAND(sample_dt_s > 0 && tick_dt_s > 0);
  for (int f_l = -1; f_l <= 1; ++f_l)
    accel_[static_cast<std::size_t>(f_l + 1)] = acceleration_of(a, Trend{static_cast<std::int8_t>(f_l), 0, 0});
  sample_ = make(a, sample_dt_s);
  tick_ = make(a, tick_dt_s);
  for (std::size_t k = 0; k < 12; ++k) {
    const std::size_t f = std::min<std::size_t>(k, 8);
    const Interval& iv = tick_[f / 3][f % 3];
    for (std::size_t i = 0; i < 3; ++i) {
      tick_lanes_.f0r[i][k] = iv.f0[i].real();
      tick_lanes_.f0i[i][k] = iv.f0[i].imag();
      tick_lanes_.f1r[i][k] = iv.f1[i].real();
      tick_lanes_.f1i[i][k] = iv.f1[i].imag();
      tick_lanes_.rotr[i][k] = iv.rot[i].real();
      tick_lanes_.roti[i][k] = iv.rot[i].imag();
    }
  }
}

void PrimitiveTable::closed_rows(const KinState& s, const Phasors& ph, int f_l, double* x,
                                 double* y, double* z) const {
  const double acc = acceleration(Trend{static_cast<std::int8_t>(f_l), 0, 0});
#if defined(__SSE2__)
  using V = lanes::Wide;
  using namespace lanes;
  constexpr std::size_t W = sizeof(V) / sizeof(double);
  const TickLanes& t = tick_lanes_;
  const V v = splat<V>(s.speed_mps), a = splat<V>(acc), half = splat<V>(0.5);
  const auto [pr, pi, mr, mi, zr, zi] = phasor_lanes<V>(ph);
  const V sx = splat<V>(s.pos_m.x()), sy = splat<V>(s.pos_m.y()), sz = splat<V>(s.pos_m.z());
  // every padded entry: the table's weights are padded with the last, so are the positions
  for (std::size_t k = 0; k < kFanPadded; k += W) {
    // displacement(): c[i] = v f0[i] + acc f1[i], then combine()'s products and sums
    V cr[3], ci[3];
    for (std::size_t i = 0; i < 3; ++i) {
      cr[i] = vadd(vmul(v, vload<V>(&t.f0r[i][k])), vmul(a, vload<V>(&t.f1r[i][k])));
      ci[i] = vadd(vmul(v, vload<V>(&t.f0i[i][k])), vmul(a, vload<V>(&t.f1i[i][k])));
    }
    const V sum_r = vsub(vmul(pr, cr[0]), vmul(pi, ci[0])), sum_i = vadd(vmul(pr, ci[0]), vmul(pi, cr[0]));
    const V dif_r = vsub(vmul(mr, cr[1]), vmul(mi, ci[1])), dif_i = vadd(vmul(mr, ci[1]), vmul(mi, cr[1]));
    vstore(x + k, vadd(sx, vmul(half, vadd(sum_r, dif_r))));
    vstore(y + k, vadd(sy, vmul(half, vsub(sum_i, dif_i))));
    vstore(z + k, vadd(sz, vadd(vmul(zr, ci[2]), vmul(zi, cr[2]))));
  }
#else
  for (std::size_t k = 0; k < kFanPadded; ++k) {
    const auto f = static_cast<int>(std::min<std::size_t>(k, 8));
    const Eigen::Vector3d p = tick_closed(
        s, ph, Trend{static_cast<std::int8_t>(f_l), static_cast<std::int8_t>(f / 3 - 1),
                     static_cast<std::int8_t>(f % 3 - 1)},
        acc, nullptr);
    x[k] = p.x();
    y[k] = p.y();
    z[k] = p.z();
  }
#endif
}

PrimitiveTable::Phasors PrimitiveTable::phasors(double pitch, double yaw) {
  return {unit_phasor(pitch + yaw), unit_phasor(pitch - yaw), unit_phasor(pitch)};
}

void PrimitiveTable::tick_fan(const Phasors& ph, TickFan& fan) const {
#if defined(__SSE2__)
  // end_direction() of every padded entry, in lanes (stored whole: the planner reads the rows
  // back in lanes, and a vector load of scalar stores waits for them to retire)
  using V = lanes::Wide;
  using namespace lanes;
  constexpr std::size_t W = sizeof(V) / sizeof(double);
  const TickLanes& t = tick_lanes_;
  const V half = splat<V>(0.5);
  const auto [pr, pi, mr, mi, zr, zi] = phasor_lanes<V>(ph);
  for (std::size_t k = 0; k < kFanPadded; k += W) {
    // cmul(ph.plus, rot[0]), cmul(ph.minus, rot[1]) and cmul(ph.pitch, rot[2])'s imaginary part
    const V r0 = vload<V>(&t.rotr[0][k]), i0 = vload<V>(&t.roti[0][k]);
    const V r1 = vload<V>(&t.rotr[1][k]), i1 = vload<V>(&t.roti[1][k]);
    const V r2 = vload<V>(&t.rotr[2][k]), i2 = vload<V>(&t.roti[2][k]);
    const V p_r = vsub(vmul(pr, r0), vmul(pi, i0)), p_i = vadd(vmul(pr, i0), vmul(pi, r0));
    const V m_r = vsub(vmul(mr, r1), vmul(mi, i1)), m_i = vadd(vmul(mr, i1), vmul(mi, r1));
    const V q_r = vsub(vmul(zr, r2), vmul(zi, i2)), q_i = vadd(vmul(zr, i2), vmul(zi, r2));
    vstore(fan.dir.x + k, vmul(half, vadd(p_r, m_r)));
    vstore(fan.dir.y + k, vmul(half, vsub(p_i, m_i)));
    vstore(fan.dir.z + k, q_i);
    // end_heading(): the plus phasor times the pitch phasor's conjugate
    vstore(fan.head_x + k, vadd(vmul(p_r, q_r), vmul(p_i, q_i)));
    vstore(fan.head_y + k, vsub(vmul(p_i, q_r), vmul(p_r, q_i)));
  }
#else
  for (int fp = -1; fp <= 1; ++fp) {
    for (int fy = -1; fy <= 1; ++fy) {
      const auto k = static_cast<std::size_t>((fp + 1) * 3 + fy + 1);
      fan.dir.set(k, end_direction(tick_[fp + 1][fy + 1], ph));
      const std::complex<double> h = end_heading(tick_[fp + 1][fy + 1], ph);
      fan.head_x[k] = h.real();
      fan.head_y[k] = h.imag();
    }
  }
  for (std::size_t k = 9; k < kFanPadded; ++k) {
    fan.dir.set(k, fan.dir.at(8));
    fan.head_x[k] = fan.head_x[8];
    fan.head_y[k] = fan.head_y[8];
  }
#endif
}

KinState PrimitiveTable::tick_by_step(const KinState& s, Trend f, Eigen::Vector3d* vel) const {
  const KinState out = step(a_, s, f, tick_dt_s_);
  if (vel) *vel = out.speed_mps * heading_vector(out.pitch_rad, out.yaw_rad);
  return out;
}

KinState PrimitiveTable::tick(const KinState& s, const Phasors& ph, Trend f,
                              Eigen::Vector3d* vel) const {
  const double acc = acceleration(f);
  const double wt = pitch_rate_of(a_, f), wy = yaw_rate_of(a_, f);
  if (tick_needs_step(s, acc, wt)) return tick_by_step(s, f, vel);
  KinState out;
  out.pos_m = tick_closed(s, ph, f, acc, vel);
  out.speed_mps = end_speed(s, acc);
  out.pitch_rad = std::clamp(s.pitch_rad + wt * tick_dt_s_, -a_.pitch_limit_rad, a_.pitch_limit_rad);
  out.yaw_rad = wrap_angle(s.yaw_rad + wy * tick_dt_s_);
  out.pitch_rate_rps = wt;
  out.yaw_rate_rps = wy;
  return out;
}

// the weights of an interval whose speed meets its bound tau before the interval's end and holds
// it from there: v(t) = v + acc t - acc (t - (T - tau))+, so each weight is the table's
// v F0 + acc F1 less acc times the integral of (t - (T - tau)) e^{iwt} over [T - tau, T], which
// is e^{iwT} G(w, tau) with G(w, tau) = integral over [0, tau] of (tau - s) e^{-iws} ds, the
// speed weight of the profile (tau - s) at frequency -w (speed_weight(tau, -1, -w, tau)). Flying
// straight on (wy = 0) the three frequencies are one, and G is taken once.
void PrimitiveTable::speed_cut_weights(const Interval& iv, double v, double acc, double tau,
                                       double wt, double wy, std::complex<double> c[3]) {
  const double w[3] = {wt + wy, wt - wy, wt};
  std::complex<double> g[3];
  g[0] = speed_weight(tau, -1.0, -w[0], tau);
  g[1] = wy == 0 ? g[0] : speed_weight(tau, -1.0, -w[1], tau);
  g[2] = wy == 0 ? g[0] : speed_weight(tau, -1.0, -w[2], tau);
  for (int k = 0; k < 3; ++k)
    c[k] = v * iv.f0[k] + acc * iv.f1[k] - acc * cmul(iv.rot[k], g[k]);
}

// piece 1, [0, t_p]: the rates (wt, wy) from the phasors `ph`, as integrate_piece; piece 2,
// [t_p, T]: level at the limit, frequencies (wy, -wy, 0), from the phasors there, which need one
// sin/cos pair: e^{i(lim +- psi)} = e^{i lim} e^{+-i psi} (e^{i lim} tabulated; e^{-i lim} is its
// conjugate)
Eigen::Vector3d PrimitiveTable::pitch_cut_displacement(Phasors& ph, double v, double acc,
                                                       double wt, double wy, double t_p,
                                                       double theta_lim, double psi_end,
                                                       double T) const {
  Eigen::Vector3d d = Eigen::Vector3d::Zero();
  if (t_p > 0) {
    std::complex<double> c[3];
    c[0] = speed_weight(v, acc, wt + wy, t_p);
    c[1] = wy == 0 ? c[0] : speed_weight(v, acc, wt - wy, t_p);
    c[2] = wy == 0 ? c[0] : speed_weight(v, acc, wt, t_p);
    d = combine(ph, c);
  }
  const std::complex<double> L = theta_lim > 0 ? limit_ph_ : std::conj(limit_ph_);
  const double len = T - t_p;
  const double psi_p = psi_end - wy * len;
  if (len > 0) {
    const std::complex<double> e = unit_phasor(psi_p);
    const Phasors q{cmul(L, e), cmul(L, std::conj(e)), L};
    std::complex<double> c[3];
    c[0] = speed_weight(v + acc * t_p, acc, wy, len);
    c[1] = wy == 0 ? c[0]
                   : (std::abs(wy * len) <= kSeriesMaxWT ? std::conj(c[0])
                                                          : speed_weight(v + acc * t_p, acc, -wy, len));
    c[2] = wy == 0 ? c[0] : speed_weight(v + acc * t_p, acc, 0.0, len);
    d += combine(q, c);
  }
  const std::complex<double> e = unit_phasor(psi_end);
  ph = {cmul(L, e), cmul(L, std::conj(e)), L};
  return d;
}

void PrimitiveTable::samples(const KinState& s, const Phasors& ph0, Trend f, int n,
                             Eigen::Vector3d* out, double* end_pitch, double* end_yaw) const {
  const double T = sample_dt_s_;
  double acc = acceleration(f);
  double wt = pitch_rate_of(a_, f);
  const double wy = yaw_rate_of(a_, f);
  int fp = f.f_pitch;
  double v = s.speed_mps;
  double theta = std::clamp(s.pitch_rad, -a_.pitch_limit_rad, a_.pitch_limit_rad);
  double psi = s.yaw_rad;
  Phasors ph = theta == s.pitch_rad ? ph0 : phasors(theta, psi);
  Eigen::Vector3d p = s.pos_m;
  for (int k = 1; k <= n; ++k) {
    const Cut cut = cut_of(v, theta, acc, wt, T);
    if (cut == Cut::kOther) {
      // both bounds met (or a speed beyond its bound): the model's own step over this interval
      KinState sk;
      sk.pos_m = p;
      sk.speed_mps = v;
      sk.pitch_rad = theta;
      sk.yaw_rad = psi;
      const Trend fk{static_cast<std::int8_t>(acc > 0 ? 1 : (acc < 0 ? -1 : 0)),
                     static_cast<std::int8_t>(fp), f.f_yaw};
      const KinState nx = step(a_, sk, fk, T);
      p = nx.pos_m;
      v = nx.speed_mps;
      theta = nx.pitch_rad;
      psi += wy * T;
      ph = phasors(theta, psi);
    } else if (cut == Cut::kPitch) {
      // pitch meets its limit at t_p and holds it: two pieces, the second level at the limit
      const double lim = wt > 0 ? a_.pitch_limit_rad : -a_.pitch_limit_rad;
      const double t_p = std::max(0.0, (lim - theta) / wt);
      psi += wy * T;
      p += pitch_cut_displacement(ph, v, acc, wt, wy, t_p, lim, psi, T);
      v += acc * T;
      theta = lim;
    } else {
      const Interval& iv = sample_[fp + 1][f.f_yaw + 1];
      if (cut == Cut::kSpeed) {
        // speed meets its bound at T - tau and holds it, the rates unchanged: the table's
        // interval less the acceleration it no longer has (speed_cut_weights)
        const double vb = acc > 0 ? a_.speed_max_mps : a_.speed_min_mps;
        const double tau = std::min(T, T - (vb - v) / acc);
        std::complex<double> c[3];
        speed_cut_weights(iv, v, acc, tau, wt, wy, c);
        p += combine(ph, c);
        v = vb;
      } else {
        p += displacement(iv, ph, v, acc);
        v += acc * T;
      }
      theta += wt * T;
      psi += wy * T;
      ph.plus = cmul(ph.plus, iv.rot[0]);
      ph.minus = cmul(ph.minus, iv.rot[1]);
      ph.pitch = cmul(ph.pitch, iv.rot[2]);
    }
    out[k] = p;
    // what has reached its bound (met inside the interval, or landed on exactly) holds it from
    // here, as step() would
    if ((acc > 0 && v >= a_.speed_max_mps) || (acc < 0 && v <= a_.speed_min_mps)) {
      v = std::clamp(v, a_.speed_min_mps, a_.speed_max_mps);
      acc = 0;
    }
    if ((wt > 0 && theta >= a_.pitch_limit_rad) || (wt < 0 && theta <= -a_.pitch_limit_rad)) {
      theta = std::clamp(theta, -a_.pitch_limit_rad, a_.pitch_limit_rad);
      wt = 0;
      fp = 0;
    }
  }
  if (end_pitch) *end_pitch = theta;
  if (end_yaw) *end_yaw = wrap_angle(psi);
}

}  // namespace uavsim
