// Tunnelling: at 300 m/s two UAVs close at 600 m/s, 300 m in a 0.5 s tick, so a check at tick
// ends alone would miss a pass entirely. The separation is measured in continuous time, so a
// head-on pass and a 99 m grazing pass (collision radii sum to 100 m) are collisions at any dt,
// and a 101 m pass is not (the oracle is two-sided). A dive onto a ridge is a terrain collision.
#include <gtest/gtest.h>
#include <lodepng.h>

#include <algorithm>
#include <cmath>

#include "helpers.h"
#include "sim/runner.h"
#include "sim/sim.h"

namespace uavsim::test {
namespace {

// smallest separation of the pair at tick ends (what a naive check would see)
struct TickSeparation : TickObserver {
  double min_m = INFINITY;
  void on_tick(const Scene&, const SimState& s) override {
    min_m = std::min(min_m, (s.uav[0].pos_m - s.uav[1].pos_m).norm());
  }
  void on_event(const Event&) override {}
};

struct PassCase {
  const char* name;
  double dt_s, lateral_m;
  int collisions;  // expected
  friend void PrintTo(const PassCase& c, std::ostream* os) { *os << c.name; }
};

class Tunnelling : public ::testing::TestWithParam<PassCase> {};

TEST_P(Tunnelling, PassAt300mps) {
  const PassCase c = GetParam();
  // gap chosen so the pair crosses mid-tick at dt 0.5: 150 m apart at one tick end, -150 m at the
  // next
  const Scene s = scene_from_json(pass_pair(c.dt_s, 300, 3150, c.lateral_m));
  TickSeparation ticks;
  Simulator sim(s, &ticks);
  const Metrics m = sim.run();
  ASSERT_TRUE(m.completed) << m.stop_reason;
  EXPECT_EQ(m.collisions, c.collisions) << "min separation " << m.min_separation_m << " m";
  // the closest approach is the lateral offset (both fly straight: avoidance none)
  EXPECT_NEAR(m.min_separation_m, c.lateral_m, 0.5);
  if (c.dt_s == 0.5) {
    EXPECT_GT(ticks.min_m, 100.0) << "the pass must fall between tick ends to test tunnelling";
  }
}

INSTANTIATE_TEST_SUITE_P(Cases, Tunnelling,
                         ::testing::Values(PassCase{"HeadOn_dt0_1", 0.1, 0, 1},
                                           PassCase{"HeadOn_dt0_5", 0.5, 0, 1},
                                           PassCase{"Grazing99m_dt0_1", 0.1, 99, 1},
                                           PassCase{"Grazing99m_dt0_5", 0.5, 99, 1},
                                           PassCase{"Miss101m_dt0_1", 0.1, 101, 0},
                                           PassCase{"Miss101m_dt0_5", 0.5, 101, 0}),
                         [](const auto& p) { return std::string(p.param.name); });

// When it happened: the head-on pair crosses at t = 3150 m / 600 m/s = 5.25 s, inside the tick
// [5.0, 5.5] at dt 0.5 and [5.2, 5.3] at dt 0.1. The closest approach is timed within its tick and
// the collision event is stamped with the end of the tick in which contact began.
class CollisionTime : public ::testing::TestWithParam<double> {};

struct Events : TickObserver {
  std::vector<Event> collisions;
  void on_tick(const Scene&, const SimState&) override {}
  void on_event(const Event& e) override {
    if (e.type == "collision") collisions.push_back(e);
  }
};

TEST_P(CollisionTime, ClosestApproachAndEventLieInTheCrossingTick) {
  const double dt = GetParam();
  const Scene s = scene_from_json(pass_pair(dt, 300, 3150, 0));
  Events ev;
  Simulator sim(s, &ev);
  const Metrics m = sim.run();
  EXPECT_NEAR(m.min_separation_time_s, 5.25, 1e-6);
  ASSERT_EQ(ev.collisions.size(), 1u);
  // contact (100 m apart) begins at (3150 - 100) / 600 = 5.083 s
  const double contact_tick_end = std::ceil(5.0833333 / dt - 1e-9) * dt;
  EXPECT_NEAR(ev.collisions[0].t_s, contact_tick_end, 1e-9) << ev.collisions[0].data.dump();
}

INSTANTIATE_TEST_SUITE_P(Dt, CollisionTime, ::testing::Values(0.1, 0.5), [](const auto& p) {
  return p.param == 0.1 ? std::string("dt0_1") : std::string("dt0_5");
});

// a 65 x 65 heightmap, 6.4 km square: a north-south ridge along x = 3200 m with a flat crest 3 km
// wide at 1000 m, falling linearly to 0 over 1 km either side
fs::path write_ridge_png(const fs::path& dir) {
  const unsigned n = 65;
  std::vector<unsigned char> img(n * n * 2);
  for (unsigned row = 0; row < n; ++row)
    for (unsigned col = 0; col < n; ++col) {
      const double x = col * 100.0;
      const double h =
          1000.0 * std::clamp(1.0 - (std::abs(x - 3200.0) - 1500.0) / 1000.0, 0.0, 1.0);
      const unsigned g = static_cast<unsigned>(std::lround(h / 1000.0 * 65535));
      img[2 * (row * n + col)] = static_cast<unsigned char>(g >> 8);  // 16-bit grey, big-endian
      img[2 * (row * n + col) + 1] = static_cast<unsigned char>(g & 0xff);
    }
  const fs::path p = dir / "ridge.png";
  EXPECT_EQ(lodepng::encode(p.string(), img, n, n, LCT_GREY, 16), 0u);
  return p;
}

class RidgeDive : public ::testing::TestWithParam<double> {};

// Diving at 45 degrees and 300 m/s, 150 m over the middle of the crest, flying along it. The
// least height any command sequence can lose before level flight is with full pitch-up (pi/6 rad/s,
// 1.5 s to level) while braking at 40 m/s^2: integral of (300 - 40 t) sin(pi/4 - pi/6 t) over
// [0, 1.5 s] = 156 m, more than the 150 m of clearance, and in 1.5 s no turn leaves the 3 km crest.
// So the sphere (R_o 50 m) must touch the terrain whatever the planner does.
TEST_P(RidgeDive, IsATerrainCollision) {
  const double dt = GetParam();
  TempDir tmp;
  const fs::path png = write_ridge_png(tmp.path);
  nlohmann::json j = {
      {"name", "ridge_dive"},
      {"dt_s", dt},
      {"duration_s", 10},
      {"avoidance", "none"},
      {"airframe", {{"speed_init_mps", 300}}},
      {"mission", {{"cruise_speed_mps", 300}, {"loiter_radius_m", 1000}}},
      {"terrain", {{"heightmap", png.string()}, {"size_m", {6400, 6400}}, {"height_max_m", 1000}}},
      {"uavs", nlohmann::json::array({{{"id", "diver"},
                                       {"position_m", {3200, 1000, 1150}},
                                       {"yaw_deg", 90},
                                       {"pitch_deg", -45},
                                       {"target_m", {3200, 6000, 1150}}}})}};
  const Scene s = parse_scene(j.dump(), tmp / "ridge.json");
  ASSERT_TRUE(s.heightmap.has_value());
  EXPECT_NEAR(s.heightmap->height_at(3200, 2000), 1000.0, 1e-6);  // the oracle's crest
  const Metrics m = run_headless(s);
  EXPECT_EQ(m.terrain_collisions, 1) << "min clearance " << m.min_terrain_clearance_m << " m";
  EXPECT_LT(m.min_terrain_clearance_m, 50.0);
}

INSTANTIATE_TEST_SUITE_P(Dt, RidgeDive, ::testing::Values(0.1, 0.5), [](const auto& p) {
  return p.param == 0.1 ? std::string("dt0_1") : std::string("dt0_5");
});

}  // namespace
}  // namespace uavsim::test
