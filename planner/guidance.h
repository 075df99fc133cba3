// planner/guidance.h: a geometric guidance law ("guidance"), the baseline against the APF.
//
// No look-ahead and no search: each tick it forms one desired velocity (the same attraction the
// APF descends: a wingman's slot velocity plus K * slot error, a target area at cruise speed, an
// orbit, the leader's frame) plus a reactive push away from every teammate the avoidance rule
// names that is inside its safety distance now (and up from terrain closer than the clearance
// straight below), then maps it to the NEAREST trend matrix: each rate to +-a or 0 by the sign of
// the heading error beyond half a rate step, the speed likewise. For the point-mass model it
// commands the desired velocity itself. It is what a hand-written autopilot outer loop would do,
// and shows what the APF's model-predicted primitives buy.
#pragma once

#include <span>
#include <vector>

#include "planner/controller.h"

namespace uavsim {

struct GuidanceParams {
  double slot_gain_per_s = 0.6;        // K: velocity per metre of slot error
  double max_correction_mps = 200.0;   // cap on K * error
  double avoid_margin_m = 100.0;       // push away inside r_i + r_j + margin ...
  double closing_margin_s = 1.0;       // ... plus this many seconds of the pair's closing speed
  double avoid_gain = 1.5;             // push = gain * speed * depth into the safety distance
  double terrain_clearance_m = 200.0;  // climb when the ground straight below is closer
  double loiter_gain = 2.0;            // radial attraction onto an orbit
  double climb_gain_per_s = 0.3;       // vertical attraction onto an orbit's altitude
  std::string validate() const;
};

std::span<const Field<GuidanceParams>> guidance_fields();

class GuidanceController final : public Controller {
 public:
  explicit GuidanceController(const GuidanceParams& p = {}) : p_(p) {}
  const char* name() const override { return "guidance"; }
  void reset(const ControllerSetup& setup) override { setup_ = setup; }
  double interaction_radius_m(const KinState& s, const Airframe& a) const override;
  Decision decide(const Observation& obs) override;
  bool thread_safe() const override { return true; }
  double frame_ahead_s() const override { return 0.0; }  // not read

  // the trend whose rates and speed change come nearest to flying v_des from s (eq. 4-5)
  static Trend nearest_trend(const Airframe& a, const KinState& s, const Eigen::Vector3d& v_des,
                             double dt_s);

 private:
  GuidanceParams p_;
  ControllerSetup setup_;
};

}  // namespace uavsim
