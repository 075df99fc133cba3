// models/primitives.h: the paper model's motion primitives at the arithmetic floor.
//
// A primitive is trend f held from a state, sampled every sample_dt_s (eq. 6). The APF scores 27
// of them per UAV per tick; stepping the model sample by sample costs three sin/cos pairs and a
// series per sample. Here the pieces of eq. (6) that depend only on the airframe and the sample
// interval are tabulated once per airframe: for each (f_pitch, f_yaw), the speed weights
// F0(w, T), F1(w, T) of the three angular frequencies w = w_pitch + w_yaw, w_pitch - w_yaw,
// w_pitch (see speed_weight), and the rotations e^{i w T}. A sample interval is then a few
// complex products on the UAV's current attitude phasors e^{i(theta +- psi)}, e^{i theta}, which
// are computed once per UAV and shared by all 27 trends. Where speed or pitch meets its bound
// inside an interval, that interval is integrated by the model's own step() and the phasors are
// recomputed.
//
// The result is the model's exact prediction up to rounding: tests/models/primitives_test.cpp
// checks it against step() sample by sample (within 1e-6 m over 48 samples, for every trend
// from random states, bounds included), well below any barrier margin (metres).
#pragma once

#include <Eigen/Core>
#include <array>
#include <complex>

#include "models/airframe.h"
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
  Eigen::Vector3d displacement(const Interval& iv, const Phasors& ph, double v, double acc) const;

  Airframe a_;
  double sample_dt_s_, tick_dt_s_;
  Table sample_, tick_;
};

}  // namespace uavsim
