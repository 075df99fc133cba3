// Soak (label "slow"): scenes/soak_1h.json, one simulated hour at dt 0.1. No warnings or
// numerical faults, no constraint violations, its expect block met, and memory steady: the
// tick loop allocates nothing, so the resident set after 60 simulated minutes is within 1 MiB
// of what it was after 10.
#include <gtest/gtest.h>

#include <fstream>

#include "helpers.h"
#include "sim/expect.h"
#include "sim/recorder.h"
#include "sim/sim.h"

namespace uavsim::test {
namespace {

// VmRSS of this process in KiB (Linux)
long vm_rss_kib() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return -1;
}

struct Watch : TickObserver {
  int warnings = 0;
  std::string first_warning;
  void on_tick(const Scene&, const SimState&) override {}
  void on_event(const Event& e) override {
    if (e.type != "warning") return;
    if (!warnings++) first_warning = std::to_string(e.t_s) + " " + e.data.dump();
  }
};

TEST(Soak, OneHourFlightIsCleanAndMemoryIsSteady) {
  const Scene s = load_scene(kSourceDir / "scenes/soak_1h.json");
  ASSERT_EQ(s.dt_s, 0.1);
  ASSERT_GE(s.duration_s, 3600.0);
  Watch w;
  Simulator sim(s, &w);
  const std::int64_t ten_min = std::llround(600 / s.dt_s), hour = std::llround(3600 / s.dt_s);
  long rss_10 = -1, rss_60 = -1;
  while (sim.step()) {
    if (sim.state().tick == ten_min) rss_10 = vm_rss_kib();
    if (sim.state().tick == hour) rss_60 = vm_rss_kib();
  }
  Metrics m = sim.state().metrics;
  ASSERT_TRUE(m.completed) << m.stop_reason;
  EXPECT_EQ(m.ticks, hour);
  EXPECT_EQ(w.warnings, 0) << "first: " << w.first_warning;
  EXPECT_EQ(m.numerical_faults, 0);
  EXPECT_EQ(m.constraint_violations, 0);
  for (const auto& r : check_expectations(s, m))
    EXPECT_TRUE(r.pass) << r.figure << " " << r.measured << " (want " << r.expected << ") "
                        << r.where;
  ASSERT_GT(rss_10, 0);
  ASSERT_GT(rss_60, 0);
  EXPECT_LT(std::abs(rss_60 - rss_10), 1024) << "VmRSS " << rss_10 << " KiB after 10 min, "
                                             << rss_60 << " KiB after 60 min of simulated time";
}

}  // namespace
}  // namespace uavsim::test
