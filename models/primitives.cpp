#include "models/primitives.h"

#include <algorithm>
#include <cmath>

#include "models/demand.h"

namespace uavsim {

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
        iv.rot[k] = std::polar(1.0, w[k] * T);
      }
    }
  }
  return t;
}

PrimitiveTable::PrimitiveTable(const Airframe& a, double sample_dt_s, double tick_dt_s)
    : a_(a), sample_dt_s_(sample_dt_s), tick_dt_s_(tick_dt_s) {
  UAVSIM_DEMAND(sample_dt_s > 0 && tick_dt_s > 0);
  sample_ = make(a, sample_dt_s);
  tick_ = make(a, tick_dt_s);
}

PrimitiveTable::Phasors PrimitiveTable::phasors(double pitch, double yaw) {
  return {std::polar(1.0, pitch + yaw), std::polar(1.0, pitch - yaw), std::polar(1.0, pitch)};
}

void PrimitiveTable::tick_fan(const Phasors& ph, TickFan& fan) const {
  for (int fp = -1; fp <= 1; ++fp) {
    for (int fy = -1; fy <= 1; ++fy) {
      const auto k = static_cast<std::size_t>((fp + 1) * 3 + fy + 1);
      fan.dir[k] = end_direction(tick_[fp + 1][fy + 1], ph);
    }
  }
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
    if (crosses_bound(v, theta, acc, wt, T)) {
      // the model's own step over this interval; after it the bound holds
      KinState sk;
      sk.pos_m = p;
      sk.speed_mps = v;
      sk.pitch_rad = theta;
      sk.yaw_rad = psi;
      const Trend fk{static_cast<std::int8_t>(acc > 0 ? 1 : (acc < 0 ? -1 : 0)),
                     static_cast<std::int8_t>(fp), f.f_yaw};
      const KinState nx = step(a_, sk, fk, T);
      p = nx.pos_m;
      // what is at its bound stops changing
      if ((acc > 0 && nx.speed_mps >= a_.speed_max_mps) || (acc < 0 && nx.speed_mps <= a_.speed_min_mps))
        acc = 0;
      if ((wt > 0 && nx.pitch_rad >= a_.pitch_limit_rad) || (wt < 0 && nx.pitch_rad <= -a_.pitch_limit_rad)) {
        wt = 0;
        fp = 0;
      }
      v = nx.speed_mps;
      theta = nx.pitch_rad;
      psi += wy * T;
      ph = phasors(theta, psi);
      out[k] = p;
      continue;
    }
    const Interval& iv = sample_[fp + 1][f.f_yaw + 1];
    p += displacement(iv, ph, v, acc);
    out[k] = p;
    v += acc * T;
    theta += wt * T;
    psi += wy * T;
    ph.plus = cmul(ph.plus, iv.rot[0]);
    ph.minus = cmul(ph.minus, iv.rot[1]);
    ph.pitch = cmul(ph.pitch, iv.rot[2]);
    // landing exactly on a bound: hold it from here (as step() would)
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
