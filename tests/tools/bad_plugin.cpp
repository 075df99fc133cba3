// tests/tools/bad_plugin.cpp: a controller plugin that misbehaves on purpose ("bad"): straight
// and level, except that wing3 gets f_pitch = 2 at tick 12 (t = 1.2 s at dt 0.1).
#include <memory>

#include "planner/controller.h"

namespace {

using namespace uavsim;

class Bad final : public Controller {
 public:
  const char* name() const override { return "bad"; }
  void reset(const ControllerSetup&) override {}
  double interaction_radius_m(const KinState&, const Airframe&) const override { return 0; }
  void begin_tick(const TickView& v) override { tick_ = v.tick; }
  Decision decide(const Observation& obs) override {
    Decision d;
    if (obs.uav == 3 && tick_ == 12) d.command.f.f_pitch = 2;
    return d;
  }

 private:
  std::int64_t tick_ = 0;
};

}  // namespace

extern "C" void uavsim_plugin_register(uavsim::PluginAddFn add) {
  add(uavsim::ControllerInfo{"bad", "returns an invalid trend once (tests)", {}, nullptr,
                             [](std::span<const double>) -> std::unique_ptr<uavsim::Controller> {
                               return std::make_unique<Bad>();
                             }});
}
