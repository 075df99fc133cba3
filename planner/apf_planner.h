// planner/apf_planner.h: the artificial-potential-field planner (section 5.3), the paper's
// controller and uavsim's default ("apf").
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
//   repulsion   for every obstacle the UAV must avoid (teammates the avoidance rule names, seen
//               through their predicted paths; terrain below the predicted samples; static
//               obstacles), a quadratic barrier W ((d_safe - d) / margin)^2 once the predicted
//               clearance d falls inside d_safe, plus a collision penalty below contact.
// A wingman's attraction is proportional-integral: the trend quantises headings to steps of
// a_psi * dt, and without the integral term the wingman settles metres off its slot, where the
// desired heading falls between two reachable ones.
// Ties go to the first command in all_trends() order, so results are deterministic.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <span>
#include <utility>
#include <string>
#include <vector>

#include "models/primitives.h"
#include "planner/attraction.h"
#include "planner/controller.h"

namespace uavsim {

// APF tuning. All distances in metres, times in seconds. Defaults are what the shipped scenes
// use; every field can be overridden in a scene's "controller" block (type "apf") or its legacy
// "planner" block. apf_fields() gives each one's range and meaning.
struct ApfParams {
  double horizon_s = 3.0;             // how long each primitive is held in the prediction
  double sample_dt_s = 0.5;           // spacing of predicted samples (closest approach between)
  double terrain_lookahead_s = 8.0;   // terrain is also checked this far ahead, along the route
  double slot_gain_per_s = 0.6;       // K: attraction of a wingman to its slot
  double max_correction_mps = 200.0;  // cap on K * error
  double slot_integral_gain_per_s2 = 0.15;  // Ki: integral attraction to the slot
  double slot_integral_zone_m = 50.0;       // the integral runs only this close to the slot
  double slot_integral_max_mps = 30.0;      // cap on Ki * integral
  double separation_margin_m = 50.0;        // teammate repulsion acts within r_i + r_j + margin ...
  double closing_margin_s = 0.5;            // ... plus this many seconds of their relative speed
  double stranger_margin_m = 150.0;         // the margin for strangers (UAVs of no common formation)
  double obstacle_margin_m = 100.0;    // obstacle repulsion acts within r_i + margin of a surface
  double terrain_clearance_m = 200.0;  // terrain repulsion acts below this height above ground
  double repulsion_weight = 4.0;
  double collision_weight = 1000.0;
  double loiter_gain = 2.0;       // radial attraction onto an orbit
  double climb_gain_per_s = 0.3;  // vertical attraction onto an orbit's altitude
  // added per trend entry that reverses its sign from the previous tick (+1 <-> -1): a flight
  // controller does not flip a rate command at 10 Hz; 0 on the way between costs nothing
  double reversal_cost = 0.02;
  // the same, while a stranger is in conflict (one that can come inside the barrier within the
  // horizon): two strangers plan against each other's last command held, and with the small
  // cost each flips its turn with the other's, every tick, flying neither way
  double stranger_reversal_cost = 1.0;
  // Two strangers closing on each other resolve as aircraft do, without talking: each turns
  // away from the side the other would pass on if both flew straight (the nearest approach of
  // the two straight lines; within a tenth of contact of dead ahead, each turns right), and the one
  // above climbs while the one below descends (level: the lower index climbs). Both see the same
  // geometry, so the senses are complementary, as TCAS's are, and each alone widens the miss.
  // Added, for each stranger whose barrier a candidate enters, in proportion to how far the
  // candidate's yaw and pitch trends are from those senses.
  double stranger_sense_cost = 1.0;

  static constexpr int kMaxSamples = PredictionGrid::kMaxSamples;
  int samples() const;          // primitive samples after t (horizon_s / sample_dt_s)
  int terrain_samples() const;  // extra straight-line samples for terrain
  // empty when valid, else "<field>: <what is valid>" (ranges, then cross-field rules)
  std::string validate() const;
};

std::span<const Field<ApfParams>> apf_fields();

class ApfPlanner final : public Controller {
 public:
  explicit ApfPlanner(const ApfParams& p = {});
  const ApfParams& params() const { return p_; }

  const char* name() const override { return "apf"; }
  void reset(const ControllerSetup& setup) override;
  PredictionGrid grid() const override;
  double interaction_radius_m(const KinState& s, const Airframe& a) const override;
  void begin_tick(const TickView& view) override;
  Decision decide(const Observation& obs) override;
  bool thread_safe() const override { return true; }
  // the turn, -1 (right) or +1 (left), that widens the miss of a stranger at p_j flying v_j
  // from this UAV at p_i flying v_i, the two in contact at contact_m (stranger_sense_cost)
  static int stranger_yaw_sense(const Eigen::Vector3d& p_i, const Eigen::Vector3d& v_i,
                                const Eigen::Vector3d& p_j, const Eigen::Vector3d& v_j,
                                double contact_m);
  // only the terrain look-ahead (fill_target_ahead) reads the frame ahead: over the primitive
  // and the look-ahead beyond it; not at all without a look-ahead
  double frame_ahead_s() const override {
    return n_terrain_ > 0 ? (n_samples_ + n_terrain_) * p_.sample_dt_s : 0.0;
  }

 private:
  double speed_now_max_ = 0;  // the fastest UAV at this tick's start
  double max_accel_up_ = 0;
  // per worker: what one decision works through, reserved once; a cache line of its own, as
  // each thread writes its vectors' ends on every decision
  struct alignas(64) Scratch {
    std::vector<int> neighbours;                // teammates to avoid (indices into teammates)
    std::vector<double> neighbour_margin;       // barrier margin of each this tick
    std::vector<std::int8_t> neighbour_yaw_sense;  // a stranger's: the turn that widens the miss
    std::vector<double> neighbour_rows;  // neighbour k's path from 3 * kPathRow * k (path_rows)
    std::vector<PathBounds> neighbour_box;   // the box around each one's path (or where it is)
    std::vector<double> neighbour_reach_sq;  // (its contact + margin + 1 mm)^2, for the box test
    std::vector<int> obstacles;
    bool stranger_near = false;  // a stranger is among the neighbours
    Prediction cand;
    Trend cand_f;  // the trend of `cand` (paper model)
    Eigen::Vector3d v_now = Eigen::Vector3d::Zero();  // the deciding UAV's velocity at t
    PrimitiveTable::TickFan fan;  // the one-tick fan of the UAV being decided
    std::array<std::pair<double, int>, 27> order;  // (attraction, tie rank) per admissible trend
    std::size_t order_min = 0;                     // where the attraction pass left the least
    // the target's own path ahead (the formation frame's prediction), per sample after t; empty
    // when there is none (the look-ahead then flies straight on)
    std::vector<Eigen::Vector3d> target_ahead;
    bool terrain_ahead_clear = false;  // no look-ahead sample beyond the primitive can matter
  };
  // the 27 trends' one-tick states by 9 * (f_l's index) + fan_index, with room for the last
  // f_l's padding (PrimitiveTable::kFanPadded)
  using TrendRows = PrimitiveTable::Rows<32>;
  Eigen::Vector3d desired_velocity(const Target& tg, const Eigen::Vector3d& goal_m,
                                   const Eigen::Vector3d& p_m,
                                   const Eigen::Vector3d& slot_integral) const;
  template <Target::Kind K>
  Eigen::Vector3d desired_velocity_of(const Target& tg, const Eigen::Vector3d& goal_m,
                                      const Eigen::Vector3d& p_m,
                                      const Eigen::Vector3d& slot_integral) const;
  template <Target::Kind K>
  void attractions(const Target& tg, const Eigen::Vector3d& goal, const Eigen::Vector3d& integral,
                   const attraction::DesiredPart& fixed, const TrendRows& p1,
                   const TrendRows& v1, const TrendRows& level,
                   std::array<double, TrendRows::kSize>& att) const;
  template <Target::Kind K>
  std::size_t attraction_pass(const Observation& obs, Scratch& sc, const PrimitiveTable& table,
                              const PrimitiveTable::Phasors& ph, const Eigen::Vector3d& goal_m,
                              const Eigen::Vector3d& integral, const Eigen::Vector3d& want,
                              bool right, double reversal_cost) const;
  // the look-ahead's end velocity: given (point mass), or the speed along the end attitude's
  // heading (paper model), whose trigonometry is done only when a look-ahead sample can matter
  struct EndVelocity {
    double speed_mps = 0, pitch_rad = 0, yaw_rad = 0;
    const Eigen::Vector3d* given = nullptr;
    double z() const { return given ? given->z() : speed_mps * model_sin(pitch_rad); }
    Eigen::Vector3d vec() const {
      return given ? *given : speed_mps * heading_vector(pitch_rad, yaw_rad);
    }
  };
  // the terrain look-ahead beyond the primitive follows the target's predicted path (the
  // formation frame's, keeping the candidate's offset from it at the primitive's end); without
  // one, `end`: straight along its final heading at the UAV's CURRENT speed, so that
  // braking cannot shorten what it looks at
  // Stops early, returning what it has summed, once attraction + that sum exceeds `beat` (the
  // best total so far): the terms are >= 0 and floating-point addition is monotone, so the full
  // sum would exceed it too, and the candidate loses either way (ties are not cut: only >)
  double repulsion(const Observation& obs, const Scratch& sc, const Prediction& cand,
                   const EndVelocity& end, double attraction, double beat) const;
  // its parts, each adding to c; the first two return true when they stopped early
  bool teammate_repulsion(const Observation& obs, const Scratch& sc, const Prediction& cand,
                          double attraction, double beat, double& c) const;
  bool obstacle_repulsion(const Observation& obs, const Scratch& sc, const Prediction& cand,
                          double attraction, double beat, double& c) const;
  void terrain_repulsion(const Observation& obs, const Scratch& sc, const Prediction& cand,
                         const EndVelocity& end, double& c) const;
  double barrier(double d, double d_contact, double margin) const;
  // decide() as named steps: what is near, the target's path ahead, the slot integral, then the
  // search over the model's commands
  void find_neighbours(const Observation& obs, Scratch& sc) const;
  void fill_target_ahead(const Observation& obs, Scratch& sc) const;
  void find_obstacles(const Observation& obs, Scratch& sc) const;
  void update_integral(const Observation& obs, Eigen::Vector3d& integral) const;
  Decision no_decision(Scratch& sc, const KinState& s) const;
  Decision decide_trend(const Observation& obs, Scratch& sc, const Eigen::Vector3d& goal_m,
                        const Eigen::Vector3d& integral);
  Decision decide_velocity(const Observation& obs, Scratch& sc, const Eigen::Vector3d& goal_m,
                           const Eigen::Vector3d& integral) const;

  ApfParams p_;
  int n_samples_ = 0, n_terrain_ = 0;  // p_.samples(), p_.terrain_samples()
  ControllerSetup setup_;
  // the paper model's primitives, one table per distinct airframe (models/primitives.h)
  std::vector<PrimitiveTable> tables_;
  std::vector<int> table_of_;  // per UAV
  std::vector<Eigen::Vector3d> slot_integral_;  // per UAV: integral of its slot error (m s)
  std::vector<Trend> last_;                     // per UAV: the trend it flew last tick
  std::vector<Scratch> scratch_;                // per worker
};

}  // namespace uavsim
