// The scene loader: defaults, resolution, and errors that name the file, the key and what is
// valid (the full bad-input catalogue runs the real binary in tests/robustness).
#include "sim/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>
#include <sstream>

#include "test_util.h"

namespace uavsim {
namespace {

std::string error_of(const std::string& json) {
  try {
    test::scene_from(json, "bad.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Scene, TableOneDefaultsAndOverrides) {
  const Scene s = test::scene_from(R"({"airframe": {"speed_max_mps": 250},
    "uavs": [{"id": "a", "position_m": [0, 0, 500], "yaw_deg": 90, "target_m": [0, 0, 0]},
             {"id": "b", "position_m": [0, 500, 500], "target_m": [0, 0, 0],
              "airframe": {"collision_radius_m": 40}}]})");
  EXPECT_EQ(s.dt_s, 0.1);
  EXPECT_EQ(s.uavs[0].airframe.collision_radius_m, 50);
  EXPECT_EQ(s.uavs[1].airframe.collision_radius_m, 40);
  EXPECT_EQ(s.uavs[1].airframe.speed_max_mps, 250);  // scene-wide override kept
  EXPECT_EQ(s.uavs[0].initial.speed_mps, 100);       // Table 1 initial speed
  EXPECT_NEAR(s.uavs[0].initial.yaw_rad, std::numbers::pi / 2, 1e-15);
  EXPECT_EQ(s.priority.order, (std::vector<int>{0, 1}));
  EXPECT_EQ(s.model, ModelKind::kPaper);
}

TEST(Scene, ErrorsNameFileKeyAndWhatIsValid) {
  const std::string uav = R"({"id": "a", "position_m": [0, 0, 500]})";
  auto has = [](const std::string& msg, std::initializer_list<const char*> parts) {
    for (const char* p : parts)
      if (msg.find(p) == std::string::npos)
        return testing::AssertionFailure() << "'" << p << "' not in: " << msg;
    return testing::AssertionSuccess();
  };
  EXPECT_TRUE(has(error_of(R"({"uavs": [)" + uav + R"(], "dt": 0.1})"),
                  {"bad.json", "dt", "unknown key", "dt_s"}));
  EXPECT_TRUE(has(error_of(R"({"uavs": [{"id": "a", "position_m": [0, 0]}]})"),
                  {"uavs[0].position_m", "3 numbers"}));
  EXPECT_TRUE(has(
      error_of(
          R"({"uavs": [{"id": "a", "position_m": [0, 0, 5], "airframe": {"collision_radius_m": -1}}]})"),
      {"uavs[0].airframe.collision_radius_m", "must lie in"}));
  EXPECT_TRUE(has(error_of(R"({"uavs": [)" + uav + "," + uav + "]}"), {"uavs[1].id", "duplicate"}));
  EXPECT_TRUE(has(error_of(R"({"uavs": []})"), {"uavs", "at least one"}));
  EXPECT_TRUE(
      has(error_of(R"({"uavs": [)" + uav + R"(], "dt_s": "NaN"})"), {"dt_s", "must be a number"}));
  EXPECT_TRUE(has(error_of(R"({"uavs": [)" + uav + R"(, {"id": "b", "position_m": [0, 500, 5]},
      {"id": "c", "position_m": [0, 900, 5]}], "mission": {"formation": {"shape": "v", "spacing_m": 60},
      "waypoints_m": [[1, 2, 3]]}})"),
                  {"mission.formation", "infeasible", "2 R_o = 100"}));
  EXPECT_TRUE(has(error_of(R"({"uavs": [)" + uav + R"(, {"id": "b", "position_m": [0, 500, 5]}],
      "mission": {"formation": {"shape": "v"}, "waypoints_m": [[1, 2, 3]], "cruise_speed_mps": 105}})"),
                  {"mission.cruise_speed_mps", "must lie in"}));
  EXPECT_TRUE(has(error_of(R"({"uavs": [)" + uav + R"(]})"), {"uavs[0].target_m", "required"}));
  EXPECT_TRUE(has(
      error_of(R"({"uavs": [)" + uav + R"(], "terrain": {"heightmap": "nope.png", "size_m": [1, 1],
      "height_max_m": 5}})"),
      {"terrain.heightmap", "nope.png"}));
  EXPECT_TRUE(has(error_of(std::string(200, '[')), {"bad.json", "nesting deeper"}));
  EXPECT_TRUE(has(error_of("{\"uavs\": [" + uav), {"bad.json", "malformed JSON"}));
}

// The start-overlap check (a sorted cell array) names the pair the all-pairs loop would: the first UAV
// in index order whose sphere overlaps an earlier one's, and the lowest such earlier index.
TEST(Scene, StartOverlapNamesTheFirstPairInIndexOrder) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> xyz(0, 1000), radius(5, 80);
  int overlapping = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 10;
    std::vector<Eigen::Vector3d> p(n);
    std::vector<double> r(n);
    std::string uavs;
    for (int i = 0; i < n; ++i) {
      p[i] = {xyz(rng), xyz(rng), 1000 + xyz(rng) / 4};
      r[i] = radius(rng);
      char b[200];
      std::snprintf(b, sizeof b,
                    R"(%s{"id": "u%d", "position_m": [%.17g, %.17g, %.17g], "airframe": {"collision_radius_m": %.17g}})",
                    i ? ", " : "", i, p[i].x(), p[i].y(), p[i].z(), r[i]);
      uavs += b;
    }
    std::string expect;
    for (int i = 0; i < n && expect.empty(); ++i)
      for (int j = 0; j < i && expect.empty(); ++j)
        if ((p[i] - p[j]).norm() < r[i] + r[j])
          expect = "uavs[" + std::to_string(i) + "].position_m: starts " +
                   [&] { std::ostringstream o; o << (p[i] - p[j]).norm(); return o.str(); }() +
                   " m from uavs[" + std::to_string(j) + "] ('u" + std::to_string(j) + "')";
    const std::string err = error_of(R"({"uavs": [)" + uavs + "]}");
    if (expect.empty()) {
      EXPECT_EQ(err.find("overlap"), std::string::npos) << err;
    } else {
      ++overlapping;
      EXPECT_NE(err.find(expect), std::string::npos) << "expected '" << expect << "' in: " << err;
    }
  }
  EXPECT_GT(overlapping, 40);  // the draw exercises both outcomes
  EXPECT_LT(overlapping, 160);
}

// uavs[i] are kept packed (MessagePack) while the file is read: every JSON number type comes
// back as written (an integer stays an integer, -0.0 and 1e-300 stay doubles)
TEST(Scene, PackedUavEntriesReadAsWritten) {
  const Scene s = test::scene_from(R"({"uavs": [
    {"id": "a", "position_m": [-0.0, 1e-300, 500], "yaw_deg": -90, "speed_mps": 150,
     "target_m": [1.5, -2, 3e5], "airframe": {"collision_radius_m": 12.25}},
    {"id": "b", "position_m": [65536123, -7, 600.5], "pitch_deg": 0.1, "target_m": [0, 0, 0]}]})");
  EXPECT_TRUE(std::signbit(s.uavs[0].initial.pos_m.x()));
  EXPECT_EQ(s.uavs[0].initial.pos_m.y(), 1e-300);
  EXPECT_EQ(s.uavs[0].initial.yaw_rad, -std::numbers::pi / 2);
  EXPECT_EQ(s.uavs[0].initial.speed_mps, 150);
  EXPECT_EQ(*s.mission.targets_m[0], Eigen::Vector3d(1.5, -2, 3e5));
  EXPECT_EQ(s.uavs[0].airframe.collision_radius_m, 12.25);
  EXPECT_EQ(s.uavs[1].initial.pos_m, Eigen::Vector3d(65536123, -7, 600.5));
  EXPECT_EQ(s.uavs[1].initial.pitch_rad, 0.1 * std::numbers::pi / 180);
  // an error inside a packed entry still names its key path
  EXPECT_NE(error_of(R"({"uavs": [{"id": "a", "position_m": [0, 0, 5]},
                                  {"id": "b", "position_m": [0, 900, 5], "yaw_deg": 400}]})")
                .find("uavs[1].yaw_deg"),
            std::string::npos);
}

TEST(Scene, CommentsAreAllowed) {
  const Scene s = test::scene_from(R"(// a scene
    {"uavs": [/* the only one */ {"id": "a", "position_m": [0, 0, 500], "target_m": [1, 1, 1]}]})");
  EXPECT_EQ(s.size(), 1u);
}

TEST(Scene, FlagOverridesAreValidatedAsFlags) {
  Scene s = test::scene_from(
      R"({"uavs": [{"id": "a", "position_m": [0, 0, 5], "target_m": [1, 1, 1]}]})");
  EXPECT_THROW(apply_overrides(s, SceneOverrides{.dt_s = -1.0}), InputError);
  EXPECT_THROW(apply_overrides(s, SceneOverrides{.model = std::string("foo")}), InputError);
  try {
    apply_overrides(s, SceneOverrides{.avoidance = std::string("all")});
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--avoidance"), std::string::npos);
  }
  apply_overrides(s, SceneOverrides{.dt_s = 0.05, .duration_s = 3.0});
  EXPECT_EQ(s.ticks(), 60);
}

}  // namespace
}  // namespace uavsim
