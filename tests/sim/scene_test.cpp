// The scene loader: defaults, resolution, and errors that name the file, the key and what is
// valid (the full bad-input catalogue runs the real binary in tests/robustness).
#include "sim/scene.h"

#include <gtest/gtest.h>

#include <numbers>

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
