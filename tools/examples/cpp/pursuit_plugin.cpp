// tools/examples/cpp/pursuit_plugin.cpp: bring your own controller, in C++, as a plugin.
//
// A controller is a class derived from uavsim::Controller (planner/controller.h). This one,
// "pursuit", flies straight at its target's velocity field with the guidance law's nearest-trend
// mapping, and avoids by reading its seniors' committed paths: when the path it would fly (its
// command held, predicted by the model itself) comes within a safety distance of a senior's
// committed path, it tries the turns and climbs and keeps the one that keeps the most distance.
//
// Build it (it is part of the uavsim build: build/libuavsim_pursuit_plugin.so), then
//   build/uavsim controllers --plugin build/libuavsim_pursuit_plugin.so
//   build/uavsim run scenes/paper_fig7.json --out out/fig7_pursuit
//       --plugin build/libuavsim_pursuit_plugin.so --controller pursuit
//   build/uavsim check --plugin build/libuavsim_pursuit_plugin.so --controller pursuit
// A scene can also name it: "controller": {"type": "pursuit", "safety_m": 150}.
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "planner/controller.h"
#include "planner/geometry.h"
#include "planner/guidance.h"

namespace {

using namespace uavsim;

struct PursuitParams {
  double safety_m = 150.0;  // keep committed paths at least this far apart
  double gain_per_s = 0.5;  // slot error to velocity
};

const Field<PursuitParams> kFields[] = {
    {{"safety_m", "m", 150.0, 0, 1e6, true, false, "keep predicted paths this far apart"},
     &PursuitParams::safety_m},
    {{"gain_per_s", "1/s", 0.5, 0, 100, true, false, "velocity per metre of slot error"},
     &PursuitParams::gain_per_s},
};

class Pursuit final : public Controller {
 public:
  explicit Pursuit(const PursuitParams& p) : p_(p) {}
  const char* name() const override { return "pursuit"; }
  void reset(const ControllerSetup& setup) override { setup_ = setup; }
  double interaction_radius_m(const KinState& s, const Airframe& a) const override {
    // anyone whose 3 s path could come within the safety distance of ours
    return 3.0 * (s.speed_mps + setup_.max_speed_mps) + a.collision_radius_m + p_.safety_m;
  }
  bool thread_safe() const override { return true; }  // no state shared between UAVs

  Decision decide(const Observation& obs) override {
    const KinState& s = *obs.state;
    const Target& tg = obs.target;
    const Eigen::Vector3d goal = tg.pos_m + tg.vel_mps * (obs.t_s - obs.target_time_s);
    Eigen::Vector3d v = tg.vel_mps + p_.gain_per_s * (goal - s.pos_m);
    if (tg.kind == Target::Kind::kArea || tg.kind == Target::Kind::kLoiter)
      v = tg.speed_mps * (goal - s.pos_m).normalized();
    Decision d;
    d.command.f = GuidanceController::nearest_trend(*obs.airframe, s, v, obs.dt_s);
    if (obs.model != ModelKind::kPaper) {
      d.command.vel_mps = v;
      return d;
    }
    // keep the preferred trend unless its path comes too close to a senior's committed one
    const double clear = clearance(obs, d.command);
    if (clear >= p_.safety_m) return d;
    double best = clear;
    for (const Trend& f : all_trends()) {
      Command c;
      c.f = f;
      const double cl = clearance(obs, c);
      if (cl > best + 1e-9) {
        best = cl;
        d.command = c;
      }
    }
    return d;
  }

 private:
  // smallest distance between the path of command c and any committed path it must avoid
  double clearance(const Observation& obs, const Command& c) const {
    Prediction mine;
    mine.n = obs.grid.samples;
    mine.pos_m[0] = obs.state->pos_m;
    predict_positions(obs.model, *obs.airframe, *obs.state, c, obs.grid.sample_dt_s,
                      std::span<Eigen::Vector3d>(mine.pos_m.data() + 1,
                                                 static_cast<std::size_t>(mine.n)));
    double d = std::numeric_limits<double>::infinity();
    for (const Teammate& t : obs.teammates) {
      if (!t.avoid || !t.path) continue;
      const int n = std::min(mine.n, t.path.n);
      for (int k = 1; k <= n; ++k)
        d = std::min(d, closest_approach(mine.pos_m[k - 1], mine.pos_m[k], t.path.pos_m[k - 1],
                                         t.path.pos_m[k]));
    }
    return d;
  }

  PursuitParams p_;
  ControllerSetup setup_;
};

}  // namespace

extern "C" void uavsim_plugin_register(uavsim::PluginAddFn add) {
  uavsim::ControllerInfo info{
      "pursuit",
      "example plugin: nearest-trend pursuit that dodges its seniors' committed paths",
      uavsim::specs_of(std::span<const uavsim::Field<PursuitParams>>(kFields)),
      nullptr,
      [](std::span<const double> v) -> std::unique_ptr<uavsim::Controller> {
        return std::make_unique<Pursuit>(
            uavsim::from_values(std::span<const uavsim::Field<PursuitParams>>(kFields), v));
      }};
  add(info);
}
