#include "planner/mission.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "models/demand.h"
#include "models/trig.h"
#include "planner/assignment.h"
#include "planner/formation.h"
#include "planner/geometry.h"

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

KinState FrameAhead::at(double tau, double v) const {
  const double u = std::clamp(tau / dt_s, 0.0, static_cast<double>(n - 1));
  const int k = std::min(static_cast<int>(u), n - 2 < 0 ? 0 : n - 2);
  const double w = n > 1 ? u - k : 0.0;
  const Sample& a = sample[static_cast<std::size_t>(k)];
  const Sample& b = sample[static_cast<std::size_t>(std::min(k + 1, n - 1))];
  KinState s;
  s.pos_m = a.pos_m + w * (b.pos_m - a.pos_m);
  s.pitch_rad = a.pitch_rad + w * (b.pitch_rad - a.pitch_rad);
  s.yaw_rad = wrap_angle(a.yaw_rad + w * wrap_angle(b.yaw_rad - a.yaw_rad));
  s.speed_mps = v;
  return s;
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
  ahead.n = 0;
  terrain_climb = false;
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
  t.slot_body_m = slot;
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
  const double dist = d.norm();
  if (dist <= m.waypoint_radius_m) return true;
  // the heading only when it can decide (the route prediction asks this at every sample)
  return dist <= 2.0 * m.waypoint_radius_m &&
         d.dot(heading_vector(lead.pitch_rad, lead.yaw_rad)) < 0.0;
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
  for (const auto& s : slots) r = std::max(r, hypot_fast(s.x(), pitch_axis ? s.z() : s.y()));
  return r;
}

// how fast the frame may turn this tick (slot speeds and accelerations within the wingmen's)
struct FrameCaps {
  double rate_yaw = 0, rate_pitch = 0, acc_yaw = 0, acc_pitch = 0;
};

FrameCaps frame_caps(const std::vector<Eigen::Vector3d>& slots, const FormationLimits& lim,
                     double v) {
  FrameCaps c;
  c.rate_yaw = max_formation_turn_rate(slots, v, lim.speed_lo_mps, lim.speed_hi_mps,
                                       lim.rate_cap_rps, false);
  c.rate_pitch =
      max_formation_turn_rate(slots, v, lim.speed_lo_mps, lim.speed_hi_mps, lim.rate_cap_rps, true);
  const double arm_y = lever_arm(slots, false), arm_p = lever_arm(slots, true);
  c.acc_yaw = std::min(arm_y > 1.0 ? lim.accel_mps2 / arm_y : 10.0 * lim.rate_cap_rps, 1e3);
  c.acc_pitch = std::min(arm_p > 1.0 ? lim.accel_mps2 / arm_p : 10.0 * lim.rate_cap_rps, 1e3);
  return c;
}

// The orbit the frame flies about the last waypoint: the loiter radius, or wider when the
// formation cannot turn that tightly (its yaw rate cap), so that the frame's orbit is one the
// leader can fly exactly. Orbiting the plain loiter radius, the frame lagged behind the
// leader's tighter turn by up to 15 degrees.
double frame_orbit_radius(const Mission& m, const FrameCaps& c, double v) {
  constexpr double kMargin = 0.8;  // of the cap, so the orbit's radial correction has room
  return c.rate_yaw > 0 ? std::max(m.loiter_radius_m, v / (kMargin * c.rate_yaw))
                        : m.loiter_radius_m;
}

// one tick of the frame: integrate the rates chosen a tick ago (when `integrate`), then choose
// new rates towards the leader's route; the pitch goal is at least `pitch_floor_rad` (terrain).
// True when that floor, not the route, set the pitch goal.
bool turn_frame(const Mission& m, const FormationLimits& lim, const FrameCaps& caps,
                const KinState& lead, int waypoint, double dt, bool integrate,
                double pitch_floor_rad, FormationFrame& f) {
  if (integrate) {
    f.yaw_rad = wrap_angle(f.yaw_rad + f.yaw_rate_rps * dt);
    f.pitch_rad =
        std::clamp(f.pitch_rad + f.pitch_rate_rps * dt, -lim.pitch_max_rad, lim.pitch_max_rad);
  }
  // where the leader should head: its waypoint, or an orbit of the last one
  Eigen::Vector3d dir;
  if (waypoint < static_cast<int>(m.waypoints_m.size())) {
    dir = m.waypoints_m[waypoint] - lead.pos_m;
  } else {
    dir = orbit_velocity(m.waypoints_m.back(), frame_orbit_radius(m, caps, lead.speed_mps),
                         m.cruise_speed_mps, lead.pos_m, 2.0, 0.3);
  }
  double yaw_goal = std::atan2(dir.y(), dir.x());
  const double route_pitch = std::atan2(dir.z(), hypot_fast(dir.x(), dir.y()));
  const bool terrain = pitch_floor_rad > route_pitch;
  double pitch_goal =
      std::clamp(std::max(route_pitch, pitch_floor_rad), -lim.pitch_max_rad, lim.pitch_max_rad);
  // a leader pushed off the frame (terrain, obstacles) takes the frame with it
  if (std::abs(wrap_angle(lead.yaw_rad - f.yaw_rad)) > 0.15) yaw_goal = lead.yaw_rad;
  if (std::abs(lead.pitch_rad - f.pitch_rad) > 0.1) pitch_goal = lead.pitch_rad;

  f.yaw_rate_rps = turn_rate(wrap_angle(yaw_goal - f.yaw_rad), f.yaw_rate_rps, caps.rate_yaw,
                             caps.acc_yaw, dt);
  f.pitch_rate_rps =
      turn_rate(pitch_goal - f.pitch_rad, f.pitch_rate_rps, caps.rate_pitch, caps.acc_pitch, dt);
  return terrain;
}

// The frame flown ahead by a leader that follows it exactly at cruise speed, with the route
// (waypoints reached on the way) and the frame's own turn limits: ms.ahead. It is integrated at
// the sample spacing (one step of ~0.5 s per sample, the rates chosen at each sample flown at the
// midpoint attitude), not tick by tick: the prediction is a look-ahead for terrain, whose
// consumers interpolate between samples anyway, and stepping it per tick cost 2 x 200 frame
// updates a tick, more than everything else in a 5-UAV formation's tick. The frame's turn law
// is stable at that step (its gain times the step is 0.25).
// `stop_above_z`: the prediction ends (a.n < kSamples) once no later sample can come down to
// that altitude (less `drop_m`, the most a member sits below the frame), flying at most
// lim.pitch_max_rad nose-down; +infinity: never. `upto_s`: it ends once the samples reach that
// far, with one beyond (FrameAhead::at interpolates between the two around any time up to it);
// the samples it has are those a longer prediction would have.
void predict_frame(const Mission& m, const FormationLimits& lim, const FrameCaps& caps,
                   const KinState& lead, double dt, double pitch_floor_rad, MissionState& ms,
                   double upto_s, double stop_above_z = std::numeric_limits<double>::infinity(),
                   double drop_m = 0.0) {
  FrameAhead& a = ms.ahead;
  const int per = std::max(1, static_cast<int>(std::lround(FrameAhead::kSampleDtS / dt)));
  const double h = a.dt_s = per * dt;
  // at(tau) reads samples floor(tau / h) and the one after: up to ceil(upto_s / h) + 1
  const int n_max = static_cast<int>(std::min<double>(
      FrameAhead::kSamples, std::ceil(std::max(upto_s, 0.0) / h) + 2));
  FormationFrame f = ms.frame;
  KinState v = f.as_leader(lead.pos_m, m.cruise_speed_mps);
  int wp = ms.waypoint;
  a.sample[0] = {v.pos_m, f.pitch_rad, f.yaw_rad};
  const double sin_pitch_max = model_sin(lim.pitch_max_rad);  // once, not per sample
  for (int k = 1; k < n_max; ++k) {
    const double p1 =
        std::clamp(f.pitch_rad + f.pitch_rate_rps * h, -lim.pitch_max_rad, lim.pitch_max_rad);
    const double y1 = f.yaw_rad + f.yaw_rate_rps * h;
    v.pos_m += m.cruise_speed_mps * h * heading_vector(0.5 * (f.pitch_rad + p1), 0.5 * (f.yaw_rad + y1));
    while (wp < static_cast<int>(m.waypoints_m.size()) && reached(m, v, m.waypoints_m[wp])) ++wp;
    turn_frame(m, lim, caps, v, wp, h, true, pitch_floor_rad, f);
    v.pitch_rad = f.pitch_rad;
    v.yaw_rad = f.yaw_rad;
    a.sample[static_cast<std::size_t>(k)] = {v.pos_m, f.pitch_rad, f.yaw_rad};
    const double left_s = (FrameAhead::kSamples - 1 - k) * h;
    if (v.pos_m.z() - drop_m - m.cruise_speed_mps * left_s * sin_pitch_max >
        stop_above_z) {
      a.n = k + 1;
      return;
    }
  }
  a.n = n_max;
}

// the most a member's position on the frame lies below the frame's origin at frame pitch
// |p| <= pitch: the slot's world z offset is x sin p + z cos p (body_to_world)
double slot_drop_m(const std::vector<Eigen::Vector3d>& slots, double pitch) {
  double d = 0;
  for (const auto& sl : slots) d = std::max(d, std::abs(sl.x()) * model_sin(std::abs(pitch)) + std::abs(sl.z()));
  return d;
}

// The lowest pitch at which the frame, flying its predicted path, keeps the leader and every
// slot kFrameTerrainClearanceM above the terrain below it: for each sample the climb from here
// over the distance to it (from 2 s on: the first samples would ask for a vertical climb over
// a few metres). -infinity when no terrain is near.
double terrain_pitch_floor(const std::vector<Eigen::Vector3d>& slots, const KinState& lead,
                           const FrameAhead& a, const WorldQuery& world, double pitch_max) {
  const double ceiling = world.terrain_max_z() + kFrameTerrainClearanceM;
  double drop_per_rad = 0, drop_z = 0;  // a slot's z offset is at most |x| |p| + |z| below
  for (const auto& sl : slots) {
    drop_per_rad = std::max(drop_per_rad, std::abs(sl.x()));
    drop_z = std::max(drop_z, std::abs(sl.z()));
  }
  double floor = -std::numeric_limits<double>::infinity();
  for (int k = 1; k < a.n; ++k) {
    const double tau = k * a.dt_s;
    if (tau < 2.0) continue;
    const auto& smp = a.sample[static_cast<std::size_t>(k)];
    // every member above the ceiling (|sin p| <= |p|): nothing to rotate
    if (smp.pos_m.z() - drop_per_rad * std::abs(smp.pitch_rad) - drop_z > ceiling + 1.0) continue;
    KinState fk;
    fk.pos_m = smp.pos_m;
    fk.pitch_rad = smp.pitch_rad;
    fk.yaw_rad = smp.yaw_rad;
    double need = -std::numeric_limits<double>::infinity();  // frame altitude it needs there
    for (std::size_t j = 0; j <= slots.size(); ++j) {
      const Eigen::Vector3d p = j == 0 ? fk.pos_m : slot_to_world(fk, slots[j - 1]);
      if (p.z() > ceiling) continue;
      const double h = world.terrain_height_below(p, std::numeric_limits<double>::infinity());
      if (std::isfinite(h)) need = std::max(need, h + kFrameTerrainClearanceM - (p.z() - fk.pos_m.z()));
    }
    if (!std::isfinite(need)) continue;
    const double run = (fk.pos_m - lead.pos_m).head<2>().norm();
    floor = std::max(floor, std::atan2(need - lead.pos_m.z(), std::max(run, 1.0)));
  }
  return std::min(floor, pitch_max);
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
  ms.lost_vel_mps[u] = k.speed_mps * Eigen::Vector3d(model_cos(k.yaw_rad), model_sin(k.yaw_rad), 0);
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

// the mission's events that are due, in order (disperse, lose a UAV, change formation)
void fire_due_events(const Mission& m, std::span<const KinState> uavs, double t_s,
                     MissionState& ms) {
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
}

// dispersed: each UAV to its own target area, then orbiting it
void disperse_targets(const Mission& m, std::span<const KinState> uavs, double t_s,
                      MissionState& ms, std::span<Target> targets, const RangeRunner& run) {
  ms.ahead.n = 0;
  ms.terrain_climb = false;
  run_ranges(run, uavs.size(), [&](std::size_t b, std::size_t e) {
    for (std::size_t i = b; i < e; ++i) {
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
  });
}

// The leader flies the formation frame: the frame ahead as it would fly without terrain, then
// the climb its terrain asks for (the prediction is redone with it, so members look ahead along
// the path the frame will fly); the frame turns, and the leader's target is its velocity
void fly_frame(const Mission& m, const FormationLimits& lim, const KinState& lead, double dt_s,
               MissionState& ms, Target& lt, const WorldQuery* world) {
  const FrameCaps caps = frame_caps(ms.slots_body_m, lim, lead.speed_mps);
  double floor = -std::numeric_limits<double>::infinity();
  if (world) {
    // (only as far as terrain could still matter: the floor counts samples with a member below
    // terrain_max_z + kFrameTerrainClearanceM)
    predict_frame(m, lim, caps, lead, dt_s, floor, ms, FrameAhead::kHorizonS,
                  world->terrain_max_z() + kFrameTerrainClearanceM + 1.0,
                  slot_drop_m(ms.slots_body_m, lim.pitch_max_rad));
    floor = terrain_pitch_floor(ms.slots_body_m, lead, ms.ahead, *world, lim.pitch_max_rad);
  }
  ms.terrain_climb =
      turn_frame(m, lim, caps, lead, ms.waypoint, dt_s, ms.frame_updates++ > 0, floor, ms.frame);
  predict_frame(m, lim, caps, lead, dt_s, floor, ms, lim.frame_ahead_s);
  lt.kind = Target::Kind::kVelocity;
  lt.pos_m = ms.waypoint < static_cast<int>(m.waypoints_m.size()) ? m.waypoints_m[ms.waypoint]
                                                                  : m.waypoints_m.back();
  lt.speed_mps = m.cruise_speed_mps;
  const KinState next = ms.frame.as_leader(lead.pos_m, m.cruise_speed_mps, dt_s);
  lt.vel_mps = m.cruise_speed_mps * heading_vector(next.pitch_rad, next.yaw_rad);
}

// every wingman's slot on the frame (eq. 7), and the formation's phase: assembled once every
// wingman is in its slot and moving with it
void slot_targets(const Mission& m, std::span<const KinState> uavs, double t_s, MissionState& ms,
                  std::span<Target> targets) {
  const KinState& lead = uavs[static_cast<std::size_t>(ms.leader)];
  bool all_in = true;
  for (std::size_t i = 0; i < uavs.size(); ++i) {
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
  for (std::size_t i = 0; i < uavs.size(); ++i)
    if (!ms.lost[i]) ms.phase[i] = p;
}

}  // namespace

void update_mission(const Mission& m, const FormationLimits& lim, std::span<const KinState> uavs,
                    double t_s, double dt_s, MissionState& ms, std::span<Target> targets,
                    const WorldQuery* world, const RangeRunner& run) {
  // the leader's route
  if (!ms.dispersed && ms.leader >= 0) {
    while (ms.waypoint < static_cast<int>(m.waypoints_m.size()) &&
           reached(m, uavs[static_cast<std::size_t>(ms.leader)], m.waypoints_m[ms.waypoint]))
      ++ms.waypoint;
  }
  fire_due_events(m, uavs, t_s, ms);
  lost_targets(uavs, ms, targets);
  if (ms.dispersed) {
    disperse_targets(m, uavs, t_s, ms, targets, run);
    return;
  }
  // formation flight: the leader flies the formation frame along its route, wingmen hold their
  // slots on it (eq. 7)
  if (ms.leader < 0) {  // every member is lost
    ms.ahead.n = 0;
    ms.terrain_climb = false;
    return;
  }
  const auto li = static_cast<std::size_t>(ms.leader);
  fly_frame(m, lim, uavs[li], dt_s, ms, targets[li], world);
  slot_targets(m, uavs, t_s, ms, targets);
}

}  // namespace uavsim
