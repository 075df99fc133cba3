// planner/mission.h: the formation manager: mission phases and every UAV's target, each tick.
//
// The lead plane (UAV 0) follows its preset waypoints (section 4.1); each wingman's target is its
// slot, recomputed every tick from the leader's current state by eq. (7). Events switch the
// formation or disperse the group, triggered by time or by the leader reaching a waypoint. After
// dispersal each UAV flies to its own target area and, on arrival, orbits it (a fixed-wing cannot
// stop).
//
// Where we depart from a literal reading of eq. (7): the trend matrix lets the leader turn only
// at the full rate or not at all, so its instantaneous attitude is a staircase, and slots
// computed from it jump by tens of metres a tick at a 300 m offset. The manager therefore keeps
// a smooth *formation frame*: the leader's position with a reference attitude whose turn rate is
// bounded so every slot's speed stays inside the wingmen's range, and whose turn acceleration is
// bounded so no slot accelerates faster than the wingmen can. The leader flies this frame's
// heading (within one trend step of it), and eq. (7) rotates the slots by the frame's attitude.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "models/airframe.h"
#include "models/kinematics.h"
#include "models/lanes.h"
#include "planner/ranges.h"
#include "planner/world_query.h"

namespace uavsim {

// kLost: the UAV lost its link and flies on straight and level; kRemoved: it left the world
enum class Phase : std::uint8_t { kAssemble, kFormation, kDisperse, kLoiter, kLost, kRemoved };
inline constexpr std::array<Phase, 6> kAllPhases = {Phase::kAssemble, Phase::kFormation,
                                                    Phase::kDisperse, Phase::kLoiter,
                                                    Phase::kLost,     Phase::kRemoved};
// the phase's name in trajectory.csv; parse_phase is its inverse (false for any other text)
const char* phase_name(Phase p);
bool parse_phase(std::string_view s, Phase* out);

struct FormationDef {
  std::string name;                           // shape name or "custom"
  std::vector<Eigen::Vector3d> slots_body_m;  // slot k: wingman k+1 in scene order
  double spacing_m = 0.0, angle_deg = 0.0;    // a named shape's parameters (make_slots)
};

// The slots of `f` for a formation of n_wingmen (<= the scene's): a named shape rebuilt for that
// many, a custom shape's own slots (the assignment then picks n_wingmen of them).
std::vector<Eigen::Vector3d> slots_for(const FormationDef& f, int n_wingmen);

struct MissionEvent {
  std::optional<double> at_time_s;  // fires when t_s >= at_time_s ...
  std::optional<int> at_waypoint;   // ... or when the leader has reached waypoint at_waypoint
  // kLose: UAV `uav` loses its link and flies on straight and level (a hazard to the rest), or
  // with `remove` leaves the world; the formation re-slots the others (emergency handling)
  enum class Action : std::uint8_t { kFormation, kDisperse, kLose } action = Action::kDisperse;
  int formation = -1;  // kFormation: index into Mission::formations
  int uav = -1;        // kLose: the UAV (index)
  bool remove = false; // kLose: leaves the world instead of flying on
};

// Immutable mission description (part of the Scene).
struct Mission {
  std::vector<FormationDef> formations;  // [0] is flown first; empty: every UAV disperses at t=0
  std::vector<Eigen::Vector3d> waypoints_m;    // the lead plane's route
  double waypoint_radius_m = 300.0;            // capture radius of a waypoint
  double cruise_speed_mps = 160.0;             // the leader's speed, and the speed to target areas
  double assembly_tolerance_m = 20.0;          // a wingman within this of its slot ...
  double assembly_speed_tolerance_mps = 10.0;  // ... moving with it (velocity) is "in formation"
  double arrival_radius_m = 300.0;             // within this of its target area a UAV has arrived
  double loiter_radius_m = 600.0;              // orbit radius over a target area
  std::vector<MissionEvent> events;            // fire in order, each once
  std::vector<std::optional<Eigen::Vector3d>> targets_m;  // per UAV: its dispersal target area
  // how the formation frame may turn (see above)
  double turn_speed_margin_mps = 20.0;  // slots keep this far inside the wingmen's speed range
  double turn_rate_fraction = 0.7;      // frame turn rate <= this x the wingmen's rate limit
  double turn_accel_fraction = 0.5;     // slot acceleration <= this x the wingmen's acceleration

  bool has_formation() const { return !formations.empty(); }
};

// What a UAV flies towards this tick.
struct Target {
  // kVelocity: fly this velocity (the leader flying the formation frame; pos_m is its waypoint)
  enum class Kind : std::uint8_t { kVelocity, kSlot, kArea, kLoiter };
  Kind kind = Kind::kVelocity;
  Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();  // waypoint, slot (world), area or orbit centre
  Eigen::Vector3d vel_mps = Eigen::Vector3d::Zero();  // kSlot: slot velocity; kVelocity: command
  double speed_mps = 0.0;                             // desired speed (kVelocity: the leader, kArea, kLoiter)
  double radius_m = 0.0;                              // orbit radius (kLoiter)
  Eigen::Vector3d slot_body_m = Eigen::Vector3d::Zero();  // kSlot: the slot (leader body frame)
};

// The formation frame: the leader's position with a smoothly turning reference attitude.
struct FormationFrame {
  double pitch_rad = 0.0, yaw_rad = 0.0;
  double pitch_rate_rps = 0.0, yaw_rate_rps = 0.0;
  // the frame as a leader state at position p and speed v, advanced by ahead_s at its rates
  KinState as_leader(const Eigen::Vector3d& p_m, double speed_mps, double ahead_s = 0.0) const;
};

// The formation frame predicted ahead along the leader's route: where the frame (and a leader
// flying it exactly at cruise speed) will be, sample k at k * dt_s from now. Filled each tick of
// formation flight, as far ahead as the controller asks (Controller::frame_ahead_s); the
// terrain look-ahead of the frame and of every member follows it, so a formation about to turn
// along a valley looks along the valley, not into the wall ahead.
struct FrameAhead {
  static constexpr int kSamples = 41;             // 0 .. 20 s at 0.5 s
  static constexpr double kSampleDtS = 0.5;       // nominal spacing (a whole number of ticks)
  static constexpr double kHorizonS = (kSamples - 1) * kSampleDtS;  // the most it predicts
  struct Sample {
    Eigen::Vector3d pos_m = Eigen::Vector3d::Zero();
    double pitch_rad = 0.0, yaw_rad = 0.0;
  };
  std::array<Sample, kSamples> sample{};
  int n = 0;          // samples filled (0: no prediction, e.g. dispersed)
  double dt_s = 0.5;  // their actual spacing
  // the frame at tau s from now (linear between samples, clamped to the last); n > 0
  KinState at(double tau_s, double speed_mps) const;
};

// Limits of the formation frame, from the wingmen's airframes and the mission's fractions, and
// how far ahead the formation manager predicts it: the manager's configuration for a run.
struct FormationLimits {
  double speed_lo_mps = 0.0, speed_hi_mps = 0.0;  // band every slot's speed must stay in
  double rate_cap_rps = 0.0;                      // frame turn rate cap
  double accel_mps2 = 0.0;                        // largest slot speed change per second
  double pitch_max_rad = 0.0;                     // the frame climbs and dives at most this steeply
  // how far ahead MissionState::ahead is predicted each tick: as far as the controller reads it
  // (Controller::frame_ahead_s, at most FrameAhead::kHorizonS), to the first sample at or past
  // that time and one more. The simulator sets it from its controller.
  double frame_ahead_s = FrameAhead::kHorizonS;
  // airframes[0] is the leader's, the rest the wingmen's
  static FormationLimits from(const Mission& m, std::span<const Airframe> airframes);
};

// Terrain the formation frame keeps its members clear of: every member's position on the
// predicted frame is kept at least this high above the terrain below it, climbing early
// enough to get there at the frame's pitch limit. Chosen above the APF's default terrain
// barrier (200 m), so that slots clear of terrain leave the wingmen's barrier silent.
constexpr double kFrameTerrainClearanceM = 260.0;

// Mutable mission progress (part of SimState). Sized by reset(); never reallocates afterwards.
//
// Emergency handling (a `lose` event): the lost UAV leaves the formation; the others keep their
// priorities and are re-slotted into the shape for one wingman fewer by the assignment of least
// total squared distance from where they are to the new slots (planner/assignment.h). If the
// leader is lost, the remaining member of highest priority takes over its route.
struct MissionState {
  FormationFrame frame;
  FrameAhead ahead;
  bool terrain_climb = false;  // terrain ahead, not the route, sets the frame's pitch this tick
  std::int64_t frame_updates = 0;
  int formation = 0;  // current formation (index into Mission::formations)
  int waypoint = 0;   // the leader's next waypoint; == size() when the route is done
  std::size_t next_event = 0;
  bool dispersed = false;
  bool assembled = false;  // every wingman reached its current slot since the last change
  std::vector<Phase> phase;
  std::vector<std::optional<double>> arrival_time_s;
  int leader = 0;                             // the UAV flying the route; -1 once none is left
  std::vector<int> slot_of;                   // per UAV: its slot in slots_body_m, or -1
  std::vector<Eigen::Vector3d> slots_body_m;  // the current shape
  std::vector<std::uint8_t> lost;             // per UAV: lost (flying on, or removed)
  std::vector<std::uint8_t> removed;          // per UAV: gone from the world
  std::vector<Eigen::Vector3d> lost_vel_mps;  // a lost UAV's straight-and-level velocity
  std::vector<int> rank;                      // priority ranks (0 = highest), for a takeover
  std::int64_t reslots = 0;                   // re-slottings so far
  std::optional<double> reslot_time_s;        // when the formation last re-slotted ...
  std::optional<double> reassembled_after_s;  // ... and how long it took to assemble again

  // `rank`: priority ranks by UAV (empty: by index)
  void reset(const Mission& m, std::span<const KinState> uavs, std::span<const int> rank = {});
};

// The formation-manager stage: fires due events, advances the leader's route, turns the
// formation frame, updates phases and fills targets[i] for every UAV (`uavs`: states at t_s).
// With `world`, the frame looks ahead at terrain (kFrameTerrainClearanceM).
// `run` takes the per-UAV work (RangeRunner; the simulator's threads): each UAV's target and
// phase are written by the thread that owns that UAV in every other stage.
void update_mission(const Mission& m, const FormationLimits& lim, std::span<const KinState> uavs,
                    double t_s, double dt_s, MissionState& ms, std::span<Target> targets,
                    const WorldQuery* world = nullptr, const RangeRunner& run = {});

// A wingman's target: eq. (7) on the formation frame of a leader at `leader_pos_m`, flying at
// `leader_speed_mps`, with the frame advanced by ahead_s.
Target slot_target(const FormationFrame& f, const Eigen::Vector3d& leader_pos_m,
                   double leader_speed_mps, const Eigen::Vector3d& slot_body_m, double ahead_s);

// Velocity field onto a counter-clockwise orbit of `radius_m` about `centre_m` at speed_mps.
Eigen::Vector3d orbit_velocity(const Eigen::Vector3d& centre_m, double radius_m, double speed_mps,
                               const Eigen::Vector3d& p_m, double radial_gain,
                               double climb_gain_per_s);

#if defined(__SSE2__)
// orbit_velocity at every lane's p (the planner's attraction pass, a trend a lane), operation for
// operation, so each lane is orbit_velocity's bits (tests/planner/attraction_test.cpp); false
// where a lane is at the centre or its heading vanishes (orbit_velocity's fallbacks): then the
// caller takes every lane through orbit_velocity
template <class L, class V = lanes::VectorOf<L>>
inline bool orbit_velocity_lanes(const Eigen::Vector3d& c, double radius, double speed, const L& p,
                                 double radial_gain, double climb_gain, L* out) {
  using namespace lanes;
  const V rx = vsub(p.x, splat<V>(c.x())), ry = vsub(p.y, splat<V>(c.y()));
  const V d = vsqrt(vadd(vmul(rx, rx), vmul(ry, ry)));
  if (!all(vgt(d, splat<V>(1e-6)))) return false;
  const V rhx = vdiv(rx, d), rhy = vdiv(ry, d);
  const V k = vmul(splat<V>(radial_gain), vdiv(vsub(splat<V>(radius), d), splat<V>(radius)));
  V hx = vadd(vneg(rhy), vmul(k, rhx)), hy = vadd(rhx, vmul(k, rhy));
  const V z = vadd(vmul(hx, hx), vmul(hy, hy));
  if (!all(vgt(z, splat<V>(0.0)))) return false;
  const V nh = vsqrt(z);
  hx = vdiv(hx, nh);
  hy = vdiv(hy, nh);
  // std::clamp, then std::max(x, 0.0): x < 0 gives 0, anything else (NaN too) x
  const V vz = clamp(vmul(splat<V>(climb_gain), vsub(splat<V>(c.z()), p.z)),
                     splat<V>(-0.3 * speed), splat<V>(0.3 * speed));
  const V h2 = vsub(splat<V>(speed * speed), vmul(vz, vz));
  const V vh = vsqrt(blend(vlt(h2, splat<V>(0.0)), splat<V>(0.0), h2));
  *out = {vmul(vh, hx), vmul(vh, hy), vz};
  return true;
}
#endif

}  // namespace uavsim
