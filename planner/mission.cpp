#include "planner/mission.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "models/demand.h"
#include "planner/assignment.h"
#include "planner/formation.h"

namespace uavsim {

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::kAssemble:
      return "assemble";
    case Phase::kFormation:
      return "formation";
    case Phase::kDisperse:
      return "disperse";
    case Phase::kLoiter:
      return "loiter";
    case Phase::kLost:
      return "lost";
    case Phase::kRemoved:
      return "removed";
  }
  return "?";
}

bool parse_phase(std::string_view s, Phase* out) {
  for (Phase p : kAllPhases) {
    if (s == phase_name(p)) {
      *out = p;
      return true;
    }
  }
  return false;
}

FormationLimits FormationLimits::from(const Mission& m, std::span<const Airframe> af) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  FormationLimits l;
  l.speed_lo_mps = af[0].speed_min_mps;
  l.speed_hi_mps = af[0].speed_max_mps;
  l.rate_cap_rps = kInf;
  l.accel_mps2 = kInf;
  l.pitch_max_rad = kInf;
  if (af.size() > 1) {
    l.speed_lo_mps = -kInf;
    l.speed_hi_mps = kInf;
  }
  for (std::size_t i = 0; i < af.size(); ++i) {
    const Airframe& a = af[i];
    l.rate_cap_rps = std::min(
        l.rate_cap_rps, m.turn_rate_fraction * std::min(a.yaw_rate_max_rps, a.pitch_rate_max_rps));
    l.pitch_max_rad = std::min(l.pitch_max_rad, 0.5 * a.pitch_limit_rad);
    if (i == 0) continue;
    l.speed_lo_mps = std::max(l.speed_lo_mps, a.speed_min_mps + m.turn_speed_margin_mps);
    l.speed_hi_mps = std::min(l.speed_hi_mps, a.speed_max_mps - m.turn_speed_margin_mps);
    l.accel_mps2 = std::min(l.accel_mps2,
                            m.turn_accel_fraction * std::min(a.accel_up_mps2, a.accel_down_mps2));
  }
  return l;
}

KinState FormationFrame::as_leader(const Eigen::Vector3d& p, double v, double ahead_s) const {
  KinState k;
  k.pos_m = p;
  k.speed_mps = v;
  k.pitch_rad = pitch_rad + pitch_rate_rps * ahead_s;
  k.yaw_rad = wrap_angle(yaw_rad + yaw_rate_rps * ahead_s);
  k.pitch_rate_rps = pitch_rate_rps;
  k.yaw_rate_rps = yaw_rate_rps;
  return k;
}

std::vector<Eigen::Vector3d> slots_for(const FormationDef& f, int n_wingmen) {
  if (f.name == "custom" || n_wingmen >= static_cast<int>(f.slots_body_m.size()))
    return f.slots_body_m;
  std::vector<Eigen::Vector3d> out;
  if (n_wingmen <= 0) return out;
  const std::string err = make_slots(f.name, n_wingmen, f.spacing_m, f.angle_deg, out);
  UAVSIM_DEMAND(err.empty());  // a shape valid for n wingmen is valid for fewer
  return out;
}

void MissionState::reset(const Mission& m, std::span<const KinState> uavs,
                         std::span<const int> ranks) {
  const std::size_t n = uavs.size();
  formation = 0;
  waypoint = 0;
  next_event = 0;
  dispersed = !m.has_formation();
  assembled = false;
  frame = FormationFrame{};
  frame.pitch_rad = uavs[0].pitch_rad;
  frame.yaw_rad = uavs[0].yaw_rad;
  frame_updates = 0;
  phase.assign(n, dispersed ? Phase::kDisperse : Phase::kAssemble);
  arrival_time_s.assign(n, std::nullopt);
  leader = 0;
  slot_of.assign(n, -1);
  for (std::size_t i = 1; i < n && m.has_formation(); ++i) slot_of[i] = static_cast<int>(i) - 1;
  slots_body_m = m.has_formation() ? m.formations[0].slots_body_m : std::vector<Eigen::Vector3d>{};
  slots_body_m.reserve(n);
  lost.assign(n, 0);
  removed.assign(n, 0);
  lost_vel_mps.assign(n, Eigen::Vector3d::Zero());
  rank.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    rank[i] = ranks.size() == n ? ranks[i] : static_cast<int>(i);
  reslots = 0;
  reslot_time_s.reset();
  reassembled_after_s.reset();
}

Target slot_target(const FormationFrame& f, const Eigen::Vector3d& leader_pos, double leader_speed,
                   const Eigen::Vector3d& slot, double ahead_s) {
  const KinState ref = f.as_leader(leader_pos, leader_speed, ahead_s);
  Target t;
  t.kind = Target::Kind::kSlot;
  t.pos_m = slot_to_world(ref, slot);  // eq. (7)
  t.vel_mps = slot_velocity(ref, slot);
  t.speed_mps = t.vel_mps.norm();
  return t;
}

Eigen::Vector3d orbit_velocity(const Eigen::Vector3d& c, double radius, double speed,
                               const Eigen::Vector3d& p, double radial_gain, double climb_gain) {
  // tangent (counter-clockwise) plus radial attraction onto the circle
  Eigen::Vector2d r(p.x() - c.x(), p.y() - c.y());
  const double d = r.norm();
  const Eigen::Vector2d rh = d > 1e-6 ? Eigen::Vector2d(r / d) : Eigen::Vector2d(1, 0);
  const Eigen::Vector2d th(-rh.y(), rh.x());
  Eigen::Vector2d h = th + radial_gain * ((radius - d) / radius) * rh;
  h.normalize();
  const double vz = std::clamp(climb_gain * (c.z() - p.z()), -0.3 * speed, 0.3 * speed);
  const double vh = std::sqrt(std::max(speed * speed - vz * vz, 0.0));
  return {vh * h.x(), vh * h.y(), vz};
}

namespace {

// the leader has reached waypoint w: inside the capture radius, or passing it abeam nearby
// (a fixed-wing whose turn circle holds the waypoint would otherwise orbit it for ever)
bool reached(const Mission& m, const KinState& lead, const Eigen::Vector3d& w) {
  const Eigen::Vector3d d = w - lead.pos_m;
  if (d.norm() <= m.waypoint_radius_m) return true;
  const Eigen::Vector3d h = heading_vector(lead.pitch_rad, lead.yaw_rad);
  return d.norm() <= 2.0 * m.waypoint_radius_m && d.dot(h) < 0.0;
}

// Turn rate towards an angle error e under a rate cap and a rate-change cap: the time-optimal
// profile sqrt(2 a |e|) far from the goal, and linear (gain kGain) near it, where the square root
// has infinite gain and would chatter, amplifying any perturbation tick after tick.
double turn_rate(double e, double rate, double rate_cap, double accel, double dt) {
  constexpr double kGain = 0.5;  // 1/s
  const double far = std::sqrt(2.0 * accel * std::abs(e)), near = kGain * std::abs(e);
  const double want = std::copysign(std::min({rate_cap, far, near}), e);
  rate += std::clamp(want - rate, -accel * dt, accel * dt);
  return std::clamp(rate, -rate_cap, rate_cap);
}

// largest distance of a slot from the leader in the plane a turn about `axis` sweeps
double lever_arm(const std::vector<Eigen::Vector3d>& slots, bool pitch_axis) {
  double r = 0;
  for (const auto& s : slots) r = std::max(r, std::hypot(s.x(), pitch_axis ? s.z() : s.y()));
  return r;
}

void turn_frame(const Mission& m, const FormationLimits& lim, const KinState& lead, double dt,
                MissionState& ms) {
  FormationFrame& f = ms.frame;
  // the frame integrates the rates it chose a tick ago
  if (ms.frame_updates++ > 0) {
    f.yaw_rad = wrap_angle(f.yaw_rad + f.yaw_rate_rps * dt);
    f.pitch_rad =
        std::clamp(f.pitch_rad + f.pitch_rate_rps * dt, -lim.pitch_max_rad, lim.pitch_max_rad);
  }
  // where the leader should head: its waypoint, or an orbit of the last one
  Eigen::Vector3d dir;
  if (ms.waypoint < static_cast<int>(m.waypoints_m.size())) {
    dir = m.waypoints_m[ms.waypoint] - lead.pos_m;
  } else {
    dir = orbit_velocity(m.waypoints_m.back(), m.loiter_radius_m, m.cruise_speed_mps, lead.pos_m,
                         2.0, 0.3);
  }
  double yaw_goal = std::atan2(dir.y(), dir.x());
  double pitch_goal = std::clamp(std::atan2(dir.z(), std::hypot(dir.x(), dir.y())),
                                 -lim.pitch_max_rad, lim.pitch_max_rad);
  // a leader pushed off the frame (terrain, obstacles) takes the frame with it
  if (std::abs(wrap_angle(lead.yaw_rad - f.yaw_rad)) > 0.15) yaw_goal = lead.yaw_rad;
  if (std::abs(lead.pitch_rad - f.pitch_rad) > 0.1) pitch_goal = lead.pitch_rad;

  const auto& slots = ms.slots_body_m;
  const double v = lead.speed_mps;
  const double cap_y = max_formation_turn_rate(slots, v, lim.speed_lo_mps, lim.speed_hi_mps,
                                               lim.rate_cap_rps, false);
  const double cap_p =
      max_formation_turn_rate(slots, v, lim.speed_lo_mps, lim.speed_hi_mps, lim.rate_cap_rps, true);
  const double arm_y = lever_arm(slots, false), arm_p = lever_arm(slots, true);
  const double acc_y = arm_y > 1.0 ? lim.accel_mps2 / arm_y : 10.0 * lim.rate_cap_rps;
  const double acc_p = arm_p > 1.0 ? lim.accel_mps2 / arm_p : 10.0 * lim.rate_cap_rps;
  f.yaw_rate_rps =
      turn_rate(wrap_angle(yaw_goal - f.yaw_rad), f.yaw_rate_rps, cap_y, std::min(acc_y, 1e3), dt);
  f.pitch_rate_rps =
      turn_rate(pitch_goal - f.pitch_rad, f.pitch_rate_rps, cap_p, std::min(acc_p, 1e3), dt);
}

// the formation's members still flying in it: the leader and the wingmen with a slot
std::vector<int> wingmen(const MissionState& ms) {
  std::vector<int> w;
  for (std::size_t i = 0; i < ms.lost.size(); ++i)
    if (!ms.lost[i] && static_cast<int>(i) != ms.leader) w.push_back(static_cast<int>(i));
  return w;
}

// Gives the remaining wingmen the slots of `f` for their number, by the assignment of least total
// squared distance from where each is to where each slot is now.
void reslot(const FormationDef& f, std::span<const KinState> uavs, MissionState& ms) {
  const std::vector<int> w = wingmen(ms);
  ms.slots_body_m = slots_for(f, static_cast<int>(w.size()));
  std::fill(ms.slot_of.begin(), ms.slot_of.end(), -1);
  if (w.empty() || ms.leader < 0) return;
  const KinState ref = ms.frame.as_leader(uavs[static_cast<std::size_t>(ms.leader)].pos_m,
                                          uavs[static_cast<std::size_t>(ms.leader)].speed_mps);
  std::vector<std::vector<double>> cost(w.size(), std::vector<double>(ms.slots_body_m.size()));
  for (std::size_t a = 0; a < w.size(); ++a)
    for (std::size_t b = 0; b < ms.slots_body_m.size(); ++b)
      cost[a][b] = (uavs[static_cast<std::size_t>(w[a])].pos_m -
                    slot_to_world(ref, ms.slots_body_m[b])).squaredNorm();
  const std::vector<int> col = min_cost_assignment(cost);
  for (std::size_t a = 0; a < w.size(); ++a) ms.slot_of[static_cast<std::size_t>(w[a])] = col[a];
}

// a `lose` event: UAV u leaves the formation; a wingman takes over a lost leader's route
void lose(const Mission& m, const MissionEvent& e, std::span<const KinState> uavs, double t_s,
          MissionState& ms) {
  const auto u = static_cast<std::size_t>(e.uav);
  if (ms.lost[u]) return;
  ms.lost[u] = 1;
  ms.removed[u] = e.remove ? 1 : 0;
  ms.phase[u] = e.remove ? Phase::kRemoved : Phase::kLost;
  ms.slot_of[u] = -1;
  const KinState& k = uavs[u];
  ms.lost_vel_mps[u] = k.speed_mps * Eigen::Vector3d(std::cos(k.yaw_rad), std::sin(k.yaw_rad), 0);
  if (!m.has_formation() || ms.dispersed) return;
  if (static_cast<int>(u) == ms.leader) {
    ms.leader = -1;
    for (std::size_t i = 0; i < ms.lost.size(); ++i)
      if (!ms.lost[i] && (ms.leader < 0 || ms.rank[i] < ms.rank[static_cast<std::size_t>(ms.leader)]))
        ms.leader = static_cast<int>(i);
    ms.frame_updates = 0;  // the frame restarts from the new leader's attitude
    if (ms.leader >= 0) {
      ms.frame.pitch_rad = uavs[static_cast<std::size_t>(ms.leader)].pitch_rad;
      ms.frame.yaw_rad = uavs[static_cast<std::size_t>(ms.leader)].yaw_rad;
      ms.frame.pitch_rate_rps = ms.frame.yaw_rate_rps = 0;
    }
  }
  reslot(m.formations[static_cast<std::size_t>(ms.formation)], uavs, ms);
  ++ms.reslots;
  ms.assembled = false;
  ms.reslot_time_s = t_s;
}

// targets of the UAVs that are out of the mission: lost ones fly on straight and level, removed
// ones stay where they left
void lost_targets(std::span<const KinState> uavs, const MissionState& ms,
                  std::span<Target> targets) {
  for (std::size_t i = 0; i < ms.lost.size(); ++i) {
    if (!ms.lost[i]) continue;
    Target& tg = targets[i];
    tg.kind = Target::Kind::kVelocity;
    tg.vel_mps = ms.removed[i] ? Eigen::Vector3d::Zero() : ms.lost_vel_mps[i];
    tg.speed_mps = tg.vel_mps.norm();
    tg.pos_m = uavs[i].pos_m + 10.0 * tg.vel_mps;  // where it heads, at its altitude
    tg.radius_m = 0;
  }
}

}  // namespace

void update_mission(const Mission& m, const FormationLimits& lim, std::span<const KinState> uavs,
                    double t_s, double dt_s, MissionState& ms, std::span<Target> targets) {
  const std::size_t n = uavs.size();

  // the leader's route
  if (!ms.dispersed && ms.leader >= 0) {
    while (ms.waypoint < static_cast<int>(m.waypoints_m.size()) &&
           reached(m, uavs[static_cast<std::size_t>(ms.leader)], m.waypoints_m[ms.waypoint]))
      ++ms.waypoint;
  }

  // due events, in order
  while (ms.next_event < m.events.size()) {
    const MissionEvent& e = m.events[ms.next_event];
    const bool due =
        (e.at_time_s && t_s >= *e.at_time_s) || (e.at_waypoint && ms.waypoint > *e.at_waypoint);
    if (!due) break;
    if (e.action == MissionEvent::Action::kDisperse) {
      ms.dispersed = true;
    } else if (e.action == MissionEvent::Action::kLose) {
      lose(m, e, uavs, t_s, ms);
    } else if (!ms.dispersed) {
      ms.formation = e.formation;
      ms.assembled = false;  // the wingmen re-assemble into the new shape
      const FormationDef& f = m.formations[static_cast<std::size_t>(e.formation)];
      if (ms.reslots == 0) {
        ms.slots_body_m = f.slots_body_m;  // every wingman keeps its scene-order slot
      } else {
        reslot(f, uavs, ms);  // fewer wingmen than the shape was written for
      }
    }
    ++ms.next_event;
  }

  lost_targets(uavs, ms, targets);
  if (ms.dispersed) {
    for (std::size_t i = 0; i < n; ++i) {
      if (ms.lost[i]) continue;
      Target& tg = targets[i];
      tg.pos_m = *m.targets_m[i];
      tg.vel_mps.setZero();
      tg.speed_mps = m.cruise_speed_mps;
      tg.radius_m = m.loiter_radius_m;
      if (ms.phase[i] != Phase::kLoiter &&
          (uavs[i].pos_m - tg.pos_m).norm() <= m.arrival_radius_m) {
        ms.phase[i] = Phase::kLoiter;
        ms.arrival_time_s[i] = t_s;
      }
      if (ms.phase[i] != Phase::kLoiter) ms.phase[i] = Phase::kDisperse;
      tg.kind = ms.phase[i] == Phase::kLoiter ? Target::Kind::kLoiter : Target::Kind::kArea;
    }
    return;
  }

  // formation flight: the leader flies the formation frame along its route, wingmen hold their
  // slots on it (eq. 7)
  if (ms.leader < 0) return;  // every member is lost
  const auto li = static_cast<std::size_t>(ms.leader);
  const KinState& lead = uavs[li];
  turn_frame(m, lim, lead, dt_s, ms);
  Target& lt = targets[li];
  lt.kind = Target::Kind::kVelocity;
  lt.pos_m = ms.waypoint < static_cast<int>(m.waypoints_m.size()) ? m.waypoints_m[ms.waypoint]
                                                                  : m.waypoints_m.back();
  lt.speed_mps = m.cruise_speed_mps;
  const KinState next = ms.frame.as_leader(lead.pos_m, m.cruise_speed_mps, dt_s);
  lt.vel_mps = m.cruise_speed_mps * heading_vector(next.pitch_rad, next.yaw_rad);

  bool all_in = true;
  for (std::size_t i = 0; i < n; ++i) {
    if (ms.slot_of[i] < 0) continue;
    targets[i] = slot_target(ms.frame, lead.pos_m, lead.speed_mps,
                             ms.slots_body_m[static_cast<std::size_t>(ms.slot_of[i])], 0.0);
    // in its slot and moving with it: a wingman passing through at speed has not assembled
    const Eigen::Vector3d v =
        uavs[i].speed_mps * heading_vector(uavs[i].pitch_rad, uavs[i].yaw_rad);
    all_in = all_in && (uavs[i].pos_m - targets[i].pos_m).norm() <= m.assembly_tolerance_m &&
             (v - targets[i].vel_mps).norm() <= m.assembly_speed_tolerance_mps;
  }
  if (!ms.assembled && all_in) {
    ms.assembled = true;
    if (ms.reslot_time_s)
      ms.reassembled_after_s = std::max(ms.reassembled_after_s.value_or(0.0), t_s - *ms.reslot_time_s);
    ms.reslot_time_s.reset();
  }
  const Phase p = ms.assembled ? Phase::kFormation : Phase::kAssemble;
  for (std::size_t i = 0; i < n; ++i)
    if (!ms.lost[i]) ms.phase[i] = p;
}

}  // namespace uavsim
