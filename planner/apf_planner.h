// planner/apf_planner.h: the artificial-potential-field planner (section 5.3).
//
// Each tick, for one UAV, it scores every admissible command against a potential field and keeps
// the lowest score. With the paper's model the commands are the 27 trend matrices f (eq. 5);
// with the point-mass model they are velocity vectors. Every command is predicted forward with
// the model itself (a motion primitive: the command held for horizon_s), so whatever is chosen
// is flyable as is, with no smoothing afterwards.
//
// The field, per command:
//   attraction  |v(t+dt) - v_des|^2 / v_max^2, where v_des descends the attractive potential:
//               a wingman's v_des = v_slot + K (slot - p), capped; a waypoint, target area or
//               orbit gives a direction at the cruise speed.
//   repulsion   for every obstacle the UAV must avoid (higher-priority teammates' predicted
//               primitives, terrain below the predicted samples, static obstacles), a quadratic
//               barrier W ((d_safe - d) / margin)^2 once the predicted clearance d falls inside
//               d_safe, plus a collision penalty below contact.
// A wingman's attraction is proportional-integral: the trend quantises headings to steps of
// a_psi * dt, and without the integral term the wingman settles metres off its slot, where the
// desired heading falls between two reachable ones.
// Ties go to the first command in all_trends() order, so results are deterministic.
#pragma once

#include <Eigen/Core>
#include <array>
#include <span>
#include <vector>

#include "models/airframe.h"
#include "models/kinematics.h"
#include "planner/geometry.h"
#include "planner/mission.h"
#include "planner/priority.h"
#include "planner/world_query.h"

namespace uavsim {

enum class ModelKind { kPaper, kPointMass };
const char* model_name(ModelKind m);
bool parse_model(const std::string& s, ModelKind* out);

// Planner tuning. All distances in metres, times in seconds. Defaults are what the shipped
// scenes use; every field can be overridden in a scene's "planner" block.
struct PlannerParams {
  double horizon_s = 3.0;             // how long each primitive is held in the prediction
  double sample_dt_s = 0.5;           // spacing of predicted samples (closest approach between)
  double terrain_lookahead_s = 8.0;   // terrain is also checked this far ahead, flying straight
  double slot_gain_per_s = 0.6;       // K: attraction of a wingman to its slot
  double max_correction_mps = 200.0;  // cap on K * error
  double slot_integral_gain_per_s2 = 0.15;  // Ki: integral attraction to the slot
  double slot_integral_zone_m = 50.0;       // the integral runs only this close to the slot
  double slot_integral_max_mps = 30.0;      // cap on Ki * integral
  double separation_margin_m = 50.0;        // teammate repulsion acts within r_i + r_j + margin ...
  double closing_margin_s = 0.5;            // ... plus this many seconds of their relative speed
  double obstacle_margin_m = 100.0;    // obstacle repulsion acts within r_i + margin of a surface
  double terrain_clearance_m = 200.0;  // terrain repulsion acts below this height above ground
  double repulsion_weight = 4.0;
  double collision_weight = 1000.0;
  double loiter_gain = 2.0;       // radial attraction onto an orbit
  double climb_gain_per_s = 0.3;  // vertical attraction onto an orbit's altitude

  static constexpr int kMaxSamples = 48;
  int samples() const;          // primitive samples after t (horizon_s / sample_dt_s)
  int terrain_samples() const;  // extra straight-line samples for terrain
  // empty when valid, else "<field>: <what is valid>"
  std::string validate() const;
};

// Predicted positions of one UAV at t + k * sample_dt_s, k = 0 .. n (k = 0: now).
struct Prediction {
  std::array<Eigen::Vector3d, PlannerParams::kMaxSamples + 1> pos_m;
  int n = 0;
};

// Per-UAV planner memory carried between ticks.
struct PlannerMemory {
  Eigen::Vector3d slot_error_integral_ms = Eigen::Vector3d::Zero();  // integral of slot error
};

// What the planner chose for one UAV.
struct Decision {
  Trend f;                                                // paper model
  Eigen::Vector3d vel_cmd_mps = Eigen::Vector3d::Zero();  // point-mass model
  double cost = 0.0;
};

// Everything shared by all UAVs' plans in one tick.
struct PlanContext {
  ModelKind model = ModelKind::kPaper;
  Avoidance avoidance = Avoidance::kPriority;
  const Priority* priority = nullptr;
  std::span<const Airframe> airframes;
  std::span<const KinState> states;         // current states (time t)
  std::span<const Prediction> predictions;  // teammates' primitives (committed ones first)
  std::span<const Obstacle> obstacles;
  const WorldQuery* world = nullptr;
  double t_s = 0.0;
  double dt_s = 0.1;
  double max_speed_mps = 300.0;  // the fastest airframe in the scene (sizes neighbour queries)
  double max_radius_m = 50.0;    // the largest collision radius in the scene
};

class ApfPlanner {
 public:
  explicit ApfPlanner(const PlannerParams& p = {});
  const PlannerParams& params() const { return p_; }

  // Plans UAV i toward `target`, which refers to time target_time_s (its position is moved on by
  // its velocity to t + dt). Writes the chosen primitive into *pred_out.
  Decision plan(const PlanContext& ctx, int i, const Target& target, double target_time_s,
                PlannerMemory& mem, Prediction* pred_out);

  // The prediction used for a teammate that has not planned yet this tick (mutual avoidance):
  // its last command held from its current state.
  void predict_hold(const PlanContext& ctx, int i, Prediction* out) const;

 private:
  Eigen::Vector3d desired_velocity(const Target& tg, const Eigen::Vector3d& goal_m,
                                   const Eigen::Vector3d& p_m, const PlannerMemory& mem) const;
  // end_vel_mps: the terrain look-ahead beyond the primitive flies straight along its final
  // heading at the UAV's CURRENT speed, so that braking cannot shorten what it looks at
  double repulsion(const PlanContext& ctx, int i, const Prediction& cand,
                   const Eigen::Vector3d& end_vel_mps) const;
  double barrier(double d, double d_contact, double margin) const;

  PlannerParams p_;
  std::vector<int> neighbours_;           // scratch, reserved once
  std::vector<double> neighbour_margin_;  // barrier margin of each neighbour this tick
  std::vector<int> obstacles_;
};

}  // namespace uavsim
