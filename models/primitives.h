// models/primitives.h: the paper model's motion primitives at the arithmetic floor.
//
// A primitive is trend f held from a state, sampled every sample_dt_s (eq. 6). The APF scores 27
// of them per UAV per tick; stepping the model sample by sample costs three sin/cos pairs and a
// series per sample. Here the pieces of eq. (6) that depend only on the airframe and the sample
// interval are tabulated once per airframe: for each (f_pitch, f_yaw), the speed weights
// F0(w, T), F1(w, T) of the three angular frequencies w = w_pitch + w_yaw, w_pitch - w_yaw,
// w_pitch (see speed_weight), and the rotations e^{i w T}. A sample interval is then a few
// complex products on the UAV's current attitude phasors e^{i(theta +- psi)}, e^{i theta}, which
// are computed once per UAV and shared by all 27 trends, and the 27 one-tick predictions share
// their end directions (TickFan: one per (f_pitch, f_yaw)). Where speed alone meets its bound
// inside an interval, the rates do not change: the table's weights less the acceleration lost
// after the cut (one series per frequency). Where pitch alone meets its limit, the interval is
// two pieces, the second level at the limit, whose phasors take one sin/cos pair. Where both
// do, the model's own step() integrates it and the phasors are recomputed.
//
// The result is the model's exact prediction up to rounding: tests/models/primitives_test.cpp
// checks it against step() sample by sample (within 1e-8 m over 48 samples, for every trend
// from random states, bounds included), far below any barrier margin (metres).
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <complex>

#include "models/airframe.h"
#include "models/demand.h"
#include "models/kinematics.h"

namespace uavsim {

class PrimitiveTable {
 public:
  // tables for intervals of sample_dt_s (primitives) and tick_dt_s (one tick ahead)
  PrimitiveTable(const Airframe& a, double sample_dt_s, double tick_dt_s);
  const Airframe& airframe() const { return a_; }

  // the attitude phasors of a state, shared by every trend from it
  struct Phasors {
    std::complex<double> plus, minus, pitch;  // e^{i(theta + psi)}, e^{i(theta - psi)}, e^{i theta}
  };
  static Phasors phasors(double pitch_rad, double yaw_rad);

  // the state one tick ahead with f held: position, speed, pitch and yaw as step(a, s, f, dt)
  // gives them (to rounding), and the velocity vector at that state
  KinState tick(const KinState& s, const Phasors& ph, Trend f, Eigen::Vector3d* vel_mps) const;
  // N vectors as rows of coordinates, aligned for the lanes
  template <std::size_t N>
  struct Rows {
    static constexpr std::size_t kSize = N;
    alignas(32) double x[N], y[N], z[N];
    Eigen::Vector3d at(std::size_t k) const { return {x[k], y[k], z[k]}; }
    void set(std::size_t k, const Eigen::Vector3d& p) {
      x[k] = p.x();
      y[k] = p.y();
      z[k] = p.z();
    }
  };
  // the nine (f_pitch, f_yaw) by fan_index, padded to 12 entries with the last (so four lanes at
  // a time read whole rows, and a padding lane holds a value of the nine)
  static constexpr std::size_t kFanPadded = 12;
  using FanRows = Rows<kFanPadded>;
  // tick() in parts, for the planner's attraction pass over the 27 trends from one state, each
  // part tick()'s own arithmetic (so its bits; tests/models/primitives_test.cpp):
  // - whether a bound is met inside the tick (then tick(), the model's own step(), is the
  //   answer): it is met when the trend of f_l alone or that of f_pitch alone meets one;
  // - otherwise the position (closed_tick_position), and the velocity at the tick's end, the end
  //   speed (f_l alone) along the fan's direction for (f_pitch, f_yaw).
  struct TickFan {
    FanRows dir;  // unit vectors, index fan_index(f)
    // the end yaw's phasor e^{i psi} = e^{i(theta + psi)} e^{-i theta} (end_heading), as
    // (cos psi, sin psi) rows: the horizontal direction of dir, for the planner's attraction
    alignas(32) double head_x[kFanPadded], head_y[kFanPadded];
  };
  static int fan_index(Trend f) { return (f.f_pitch + 1) * 3 + f.f_yaw + 1; }
  void tick_fan(const Phasors& ph, TickFan& fan) const;
  bool tick_meets_bound(const KinState& s, Trend f) const {
    return tick_needs_step(s, acceleration(f), pitch_rate_of(a_, f));
  }
  // acceleration_of(a, f), step()'s, read from a table made from it: the f_l of the trends a
  // decision visits follow no pattern a predictor learns, and the two branches of its
  // comparison chain mispredicted 0.4 M times in the 1000-UAV bench
  double acceleration(Trend f) const {
    UAVSIM_ASSERT(f.f_l >= -1 && f.f_l <= 1);  // a trend entry (commands are checked on entry)
    return accel_[static_cast<std::size_t>(f.f_l + 1)];
  }
  double tick_end_speed(const KinState& s, Trend f) const { return end_speed(s, acceleration(f)); }
  Eigen::Vector3d closed_tick_position(const KinState& s, const Phasors& ph, Trend f) const {
    return tick_closed(s, ph, f, acceleration(f), nullptr);
  }
  // closed_tick_position of the nine (f_pitch, f_yaw) with f_l, into out's entries at + fan_index
  // and padded (at + 9 .. at + 11 repeat the last): the same arithmetic in vector lanes, four or
  // two trends at a time, so the same bits
  template <std::size_t N>
  void closed_tick_positions(const KinState& s, const Phasors& ph, int f_l, Rows<N>& out,
                             std::size_t at = 0) const {
    static_assert(N >= kFanPadded);
    UAVSIM_ASSERT(at + kFanPadded <= N);
    closed_rows(s, ph, f_l, out.x + at, out.y + at, out.z + at);
  }

  // positions at s + k * sample_dt_s, k = 1 .. n, into out[1 .. n] (out[0] is not touched), and
  // the pitch and yaw at the last sample
  void samples(const KinState& s, const Phasors& ph, Trend f, int n, Eigen::Vector3d* out,
               double* end_pitch_rad, double* end_yaw_rad) const;

 private:
  struct Interval {
    std::complex<double> f0[3], f1[3];  // F0, F1 of w+, w-, w_pitch
    std::complex<double> rot[3];        // e^{i w T}
  };
  // [f_pitch + 1][f_yaw + 1]
  using Table = std::array<std::array<Interval, 3>, 3>;
  static Table make(const Airframe& a, double T);
  static Eigen::Vector3d displacement(const Interval& iv, const Phasors& ph, double v, double acc);
  // eq. (6)'s displacement from the three frequencies' speed weights c (F of w+, w-, w_pitch)
  static Eigen::Vector3d combine(const Phasors& ph, const std::complex<double> c[3]);
  static void speed_cut_weights(const Interval& iv, double v, double acc, double tau, double wt,
                                double wy, std::complex<double> c[3]);
  // which bound [0, T] meets before its end, from a state within its bounds; kOther (both, or
  // a speed beyond its bound: step() takes it) only when one is met
  enum class Cut { kNone, kSpeed, kPitch, kOther };
  Cut cut_of(double v, double theta, double acc, double w_pitch, double T) const {
    const bool speed = speed_crosses(v, acc, T), pitch = pitch_crosses(theta, w_pitch, T);
    if (!speed && !pitch) return Cut::kNone;
    if (speed && pitch) return Cut::kOther;
    if (!(v >= a_.speed_min_mps && v <= a_.speed_max_mps)) return Cut::kOther;
    return speed ? Cut::kSpeed : Cut::kPitch;
  }
  // the displacement over [0, T] of an interval whose pitch meets its limit at t_p and holds it;
  // `ph` becomes the phasors at its end (theta at the limit, yaw psi_end)
  Eigen::Vector3d pitch_cut_displacement(Phasors& ph, double v, double acc, double wt, double wy,
                                         double t_p, double theta_lim, double psi_end,
                                         double T) const;
  // does [0, T] from (v, theta) reach a speed or pitch bound before its end (an exact hit at the
  // end is no cut: step() would split there at T, a piece of length 0)?
  bool crosses_bound(double v, double theta, double acc, double w_pitch, double T) const {
    return speed_crosses(v, acc, T) || pitch_crosses(theta, w_pitch, T);
  }
  bool speed_crosses(double v, double acc, double T) const {
    return (acc > 0 && v + acc * T > a_.speed_max_mps) || (acc < 0 && v + acc * T < a_.speed_min_mps);
  }
  bool pitch_crosses(double theta, double w_pitch, double T) const {
    return (w_pitch > 0 && theta + w_pitch * T > a_.pitch_limit_rad) ||
           (w_pitch < 0 && theta + w_pitch * T < -a_.pitch_limit_rad);
  }
  // one tick goes through step() when a bound is met inside it, or pitch starts beyond its
  // limit (or is not a number): step() clamps it
  bool tick_needs_step(const KinState& s, double acc, double w_pitch) const {
    return !(s.pitch_rad >= -a_.pitch_limit_rad && s.pitch_rad <= a_.pitch_limit_rad) ||
           crosses_bound(s.speed_mps, s.pitch_rad, acc, w_pitch, tick_dt_s_);
  }
  // closed_tick_positions into kFanPadded entries of each row
  void closed_rows(const KinState& s, const Phasors& ph, int f_l, double* x, double* y,
                   double* z) const;
  // step() over one tick, and the velocity vector at its end
  KinState tick_by_step(const KinState& s, Trend f, Eigen::Vector3d* vel_mps) const;
  // the speed one tick on at acceleration acc, within the airframe's range
  double end_speed(const KinState& s, double acc) const {
    return std::clamp(s.speed_mps + acc * tick_dt_s_, a_.speed_min_mps, a_.speed_max_mps);
  }
  // the heading at an interval's end from the rotated phasors: no more trigonometry
  static Eigen::Vector3d end_direction(const Interval& iv, const Phasors& ph);
  // the yaw phasor at the interval's end: cmul(ph.plus, rot[0]) times conj(cmul(ph.pitch, rot[2]))
  static std::complex<double> end_heading(const Interval& iv, const Phasors& ph);
  // the closed form over one tick (no bound met): position, and velocity at its end
  Eigen::Vector3d tick_closed(const KinState& s, const Phasors& ph, Trend f, double acc,
                              Eigen::Vector3d* vel_mps) const;

  // tick_'s speed weights and rotations by fan_index, for closed_tick_positions' and
  // tick_fan's lanes: real and imaginary parts of f0[i], f1[i] and rot[i], padded to 12 entries
  // with the last
  struct TickLanes {
    double f0r[3][12], f0i[3][12], f1r[3][12], f1i[3][12], rotr[3][12], roti[3][12];
  };

  Airframe a_;
  std::array<double, 3> accel_;  // by f_l + 1: -a_down, 0, a_up
  std::complex<double> limit_ph_;  // e^{i pitch_limit}: the pitch phasor at the upper limit
  double sample_dt_s_, tick_dt_s_;
  Table sample_, tick_;
  TickLanes tick_lanes_;
};

// a * b as std::complex's operator* computes it for finite operands (the same products and
// sums, so the same bits under -ffp-contract=off), without the C99 Annex G recovery of infinite
// results it carries; the phasors and table entries here are finite
inline std::complex<double> cmul(std::complex<double> a, std::complex<double> b) {
  return {a.real() * b.real() - a.imag() * b.imag(), a.real() * b.imag() + a.imag() * b.real()};
}

inline Eigen::Vector3d PrimitiveTable::end_direction(const Interval& iv, const Phasors& ph) {
  const std::complex<double> p = cmul(ph.plus, iv.rot[0]), m = cmul(ph.minus, iv.rot[1]);
  const std::complex<double> z = cmul(ph.pitch, iv.rot[2]);
  return {0.5 * (p.real() + m.real()), 0.5 * (p.imag() - m.imag()), z.imag()};
}

inline std::complex<double> PrimitiveTable::end_heading(const Interval& iv, const Phasors& ph) {
  const std::complex<double> p = cmul(ph.plus, iv.rot[0]), z = cmul(ph.pitch, iv.rot[2]);
  return {p.real() * z.real() + p.imag() * z.imag(), p.imag() * z.real() - p.real() * z.imag()};
}

// eq. (6) over one interval, as in models/kinematics.cpp's integrate_piece
inline Eigen::Vector3d PrimitiveTable::combine(const Phasors& ph, const std::complex<double> c[3]) {
  const std::complex<double> sum = cmul(ph.plus, c[0]);
  const std::complex<double> diff = cmul(ph.minus, c[1]);
  const std::complex<double>& w = c[2];
  return {0.5 * (sum.real() + diff.real()), 0.5 * (sum.imag() - diff.imag()),
          ph.pitch.real() * w.imag() + ph.pitch.imag() * w.real()};
}

inline Eigen::Vector3d PrimitiveTable::displacement(const Interval& iv, const Phasors& ph,
                                                    double v, double acc) {
  const std::complex<double> c[3] = {v * iv.f0[0] + acc * iv.f1[0], v * iv.f0[1] + acc * iv.f1[1],
                                     v * iv.f0[2] + acc * iv.f1[2]};
  return combine(ph, c);
}

inline Eigen::Vector3d PrimitiveTable::tick_closed(const KinState& s, const Phasors& ph, Trend f,
                                                   double acc, Eigen::Vector3d* vel) const {
  const Interval& iv = tick_[f.f_pitch + 1][f.f_yaw + 1];
  if (vel) *vel = end_speed(s, acc) * end_direction(iv, ph);
  return s.pos_m + displacement(iv, ph, s.speed_mps, acc);
}

}  // namespace uavsim
