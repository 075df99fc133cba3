#include "planner/formation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "models/trig.h"

namespace uavsim {

Eigen::Matrix3d body_to_world(double pitch_rad, double yaw_rad) {
  const std::complex<double> ep = unit_phasor(pitch_rad), ey = unit_phasor(yaw_rad);
  const double ct = ep.real(), st = ep.imag(), cp = ey.real(), sp = ey.imag();
  Eigen::Matrix3d r;
  r.col(0) << ct * cp, ct * sp, st;    // forward (eq. 6 heading)
  r.col(1) << sp, -cp, 0.0;            // right, horizontal
  r.col(2) << -st * cp, -st * sp, ct;  // up
  return r;
}

Eigen::Vector3d slot_to_world(const KinState& leader, const Eigen::Vector3d& slot_body_m) {
  return leader.pos_m + body_to_world(leader.pitch_rad, leader.yaw_rad) * slot_body_m;  // eq. (7)
}

Eigen::Vector3d slot_velocity(const KinState& leader, const Eigen::Vector3d& slot_body_m) {
  const std::complex<double> ep = unit_phasor(leader.pitch_rad), ey = unit_phasor(leader.yaw_rad);
  const double ct = ep.real(), st = ep.imag(), cp = ey.real(), sp = ey.imag();
  const double wt = leader.pitch_rate_rps, wp = leader.yaw_rate_rps;
  // d/dt of the three columns of body_to_world
  const Eigen::Vector3d dfwd(-st * cp * wt - ct * sp * wp, -st * sp * wt + ct * cp * wp, ct * wt);
  const Eigen::Vector3d dright(cp * wp, sp * wp, 0.0);
  const Eigen::Vector3d dup(-ct * cp * wt + st * sp * wp, -ct * sp * wt - st * cp * wp, -st * wt);
  const Eigen::Vector3d lead_v =
      leader.speed_mps * heading_vector(leader.pitch_rad, leader.yaw_rad);
  return lead_v + dfwd * slot_body_m.x() + dright * slot_body_m.y() + dup * slot_body_m.z();
}

const std::vector<std::string>& formation_shape_names() {
  static const std::vector<std::string> kNames = {
      "v", "wedge", "line_abreast", "echelon_left", "echelon_right", "column", "diamond"};
  return kNames;
}

std::string make_slots(const std::string& shape, int n, double spacing_m, double angle_deg,
                       std::vector<Eigen::Vector3d>& out) {
  out.clear();
  if (n < 0) return "needs a non-negative number of wingmen";
  const double a = angle_deg * std::numbers::pi / 180.0;
  const std::complex<double> e = unit_phasor(a);
  const double back = e.real(), side = e.imag();
  for (int k = 0; k < n; ++k) {
    const int rank = k / 2 + 1;                   // alternating shapes: 1, 1, 2, 2, ...
    const double lr = (k % 2 == 0) ? 1.0 : -1.0;  // first to the right, then left
    Eigen::Vector3d s;
    if (shape == "v" || shape == "wedge") {
      s << -rank * spacing_m * back, lr * rank * spacing_m * side, 0.0;
    } else if (shape == "line_abreast") {
      s << 0.0, lr * rank * spacing_m, 0.0;
    } else if (shape == "echelon_right" || shape == "echelon_left") {
      const double dir = shape == "echelon_right" ? 1.0 : -1.0;
      s << -(k + 1) * spacing_m * back, dir * (k + 1) * spacing_m * side, 0.0;
    } else if (shape == "column") {
      s << -(k + 1) * spacing_m, 0.0, 0.0;
    } else if (shape == "diamond") {
      if (n > 3)
        return "a diamond holds the leader and at most 3 wingmen (got " + std::to_string(n) + ")";
      const double d = spacing_m * std::sqrt(0.5);
      if (k == 0) s << -d, d, 0.0;
      if (k == 1) s << -d, -d, 0.0;
      if (k == 2) s << -2 * d, 0.0, 0.0;
    } else {
      return "unknown shape '" + shape + "'";
    }
    out.push_back(s);
  }
  return {};
}

double min_slot_separation(const std::vector<Eigen::Vector3d>& slots) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < slots.size(); ++i) {
    best = std::min(best, slots[i].norm());  // the leader sits at the body origin
    for (std::size_t j = i + 1; j < slots.size(); ++j)
      best = std::min(best, (slots[i] - slots[j]).norm());
  }
  return best;
}

namespace {

// largest omega in [0, cap] with lo <= sqrt((f^2 + r^2) w^2 + 2 v r w + v^2) <= hi on [0, omega]
double slot_rate_limit(double f, double r, double v, double lo, double hi, double cap) {
  const double a = f * f + r * r;
  if (a <= 0) return cap;
  double w = cap;
  // upper speed bound: q(w) = a w^2 + 2 v r w + v^2 - hi^2 <= 0; q(0) < 0, take the positive root
  {
    const double c = v * v - hi * hi;
    const double disc = v * v * r * r - a * c;
    if (disc >= 0) w = std::min(w, (-v * r + std::sqrt(disc)) / a);
  }
  // lower speed bound: q(w) = a w^2 + 2 v r w + v^2 - lo^2 >= 0; q(0) > 0; the first positive root
  {
    const double c = v * v - lo * lo;
    const double disc = v * v * r * r - a * c;
    if (disc >= 0) {
      const double w1 = (-v * r - std::sqrt(disc)) / a;
      if (w1 > 0) w = std::min(w, w1);
    }
  }
  return std::max(w, 0.0);
}

}  // namespace

double max_formation_turn_rate(const std::vector<Eigen::Vector3d>& slots, double speed_mps,
                               double lo, double hi, double cap, bool pitch_axis) {
  if (!(hi - lo > 2e-6)) return 0.0;
  // a leader outside the band is treated as sitting on its edge, so it can always turn a little
  const double v = std::clamp(speed_mps, lo + 1e-6, hi - 1e-6);
  double w = cap;
  for (const auto& s : slots) {
    const double lateral = pitch_axis ? s.z() : s.y();
    for (double sign : {1.0, -1.0})
      w = std::min(w, slot_rate_limit(s.x(), sign * lateral, v, lo, hi, cap));
  }
  return w;
}

}  // namespace uavsim
