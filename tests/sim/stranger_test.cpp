// Strangers (UAVs of no common formation) in the full tick loop: each plans against the others'
// last command held (planner/priority.h), which without damping makes them chatter.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <sstream>

#include "planner/apf_planner.h"
#include "sim/scene.h"
#include "sim/sim.h"
#include "test_util.h"

namespace uavsim {
namespace {

// n strangers evenly on a 3 km circle, all flying at its centre towards the far side: every pair
// meets near the centre at once (the antipodal-circle test of multi-robot avoidance)
Scene circle(int n, double stranger_reversal_cost) {
  std::ostringstream js;
  js.precision(17);
  js << "{\"name\": \"circle\", \"dt_s\": 0.1, \"duration_s\": 60,"
     << " \"mission\": {\"cruise_speed_mps\": 160, \"arrival_radius_m\": 300,"
     << " \"loiter_radius_m\": 600},"
     << " \"controller\": {\"type\": \"apf\", \"stranger_reversal_cost\": "
     << stranger_reversal_cost << "}, \"uavs\": [";
  for (int i = 0; i < n; ++i) {
    const double a = 2 * std::numbers::pi * i / n, r = 3000;
    const double yaw_deg = std::remainder(a * 180 / std::numbers::pi + 180, 360);
    js << (i ? ", " : "") << "{\"id\": \"u" << i << "\", \"position_m\": [" << r * std::cos(a)
       << ", " << r * std::sin(a) << ", 1000], \"yaw_deg\": " << yaw_deg
       << ", \"speed_mps\": 160, \"target_m\": [" << -1.5 * r * std::cos(a) << ", "
       << -1.5 * r * std::sin(a) << ", 1000]}";
  }
  js << "]}";
  return test::scene_from(js.str(), "circle.json");
}

Metrics fly(const Scene& s) {
  Simulator sim(s);
  return sim.run();
}

// Measured: 16 strangers reverse a trend entry on at most 2.4 % of ticks with the plain
// reversal_cost (0.02) and 0.9 % with stranger_reversal_cost (1), and pass at 242.7 m and
// 268.1 m: held to the turn it chose, each strays less and keeps wider apart
TEST(Strangers, AReversalCostInConflictStopsTheirTurnsFlippingTogether) {
  const Metrics damped = fly(circle(16, ApfParams{}.stranger_reversal_cost));
  const Metrics plain = fly(circle(16, ApfParams{}.reversal_cost));
  EXPECT_EQ(damped.collisions, 0);
  EXPECT_EQ(plain.collisions, 0);
  EXPECT_LT(damped.max_trend_reversal_fraction(), 0.015);
  EXPECT_GT(plain.max_trend_reversal_fraction(), 0.02);
  EXPECT_GT(damped.min_separation_m, plain.min_separation_m + 10);
}

}  // namespace
}  // namespace uavsim
