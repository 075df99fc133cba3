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
// reversal_cost (0.02) and 0.6 % with stranger_reversal_cost (1), and pass at 217.3 m and
// 260.9 m: held to the turn it chose, each strays less and keeps wider apart
TEST(Strangers, AReversalCostInConflictStopsTheirTurnsFlippingTogether) {
  const Metrics damped = fly(circle(16, ApfParams{}.stranger_reversal_cost));
  const Metrics plain = fly(circle(16, ApfParams{}.reversal_cost));
  EXPECT_EQ(damped.collisions, 0);
  EXPECT_EQ(plain.collisions, 0);
  EXPECT_LT(damped.max_trend_reversal_fraction(), 0.015);
  EXPECT_GT(plain.max_trend_reversal_fraction(), 0.02);
  EXPECT_GT(damped.min_separation_m, plain.min_separation_m + 10);
}

// Two strangers head on, b offset by `offset_m` to the right of each: both at 100 m/s, level,
// each to a target beyond the other on its own line
Scene offset_pair(double offset_m) {
  std::ostringstream js;
  js << "{\"name\": \"pair\", \"dt_s\": 0.1, \"duration_s\": 40,"
     << " \"mission\": {\"cruise_speed_mps\": 100, \"arrival_radius_m\": 300,"
     << " \"loiter_radius_m\": 600}, \"controller\": {\"type\": \"apf\"}, \"uavs\": ["
     << "{\"id\": \"a\", \"position_m\": [0, 0, 1000], \"yaw_deg\": 0, \"speed_mps\": 100,"
     << " \"target_m\": [8000, 0, 1000]},"
     << " {\"id\": \"b\", \"position_m\": [3000, " << -offset_m
     << ", 1000], \"yaw_deg\": 180, \"speed_mps\": 100, \"target_m\": [-5000, " << -offset_m
     << ", 1000]}]}";
  return test::scene_from(js.str(), "pair.json");
}

// Measured: met dead ahead, the pair passes at 349.5 m; offset 50-250 m to each other's right,
// at 348.7-352.5 m. Each turns away from the side the other would pass on (ApfParams::
// stranger_sense_cost), so an offset starts the miss, never a crossing. With "both turn right"
// at any offset, the offset pairs passed at 257.4 m (50 m), 312.0 m (100 m) and 316.4 m (250 m):
// each turned into the other's side, and the barrier alone had to undo it.
TEST(Strangers, APairOffsetToEachOthersRightPassesAsWideAsOneMetDeadAhead) {
  const double dead_ahead = fly(offset_pair(0)).min_separation_m;
  EXPECT_GT(dead_ahead, 300);
  for (const double offset : {50.0, 100.0, 150.0, 200.0, 250.0}) {
    const Metrics m = fly(offset_pair(offset));
    EXPECT_EQ(m.collisions, 0);
    EXPECT_GT(m.min_separation_m, 0.98 * dead_ahead) << "offset " << offset << " m";
  }
}

}  // namespace
}  // namespace uavsim
