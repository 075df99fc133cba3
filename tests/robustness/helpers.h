// tests/robustness/helpers.h: running the real uavsim binary, scene text helpers (temp dirs,
// files and shell commands: tests/test_support.h).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "sim/scene.h"
#include "tests/test_support.h"

namespace uavsim::test {

namespace fs = std::filesystem;

inline const fs::path kSourceDir = UAVSIM_SOURCE_DIR;

// scene overrides that change only the duration
inline SceneOverrides duration(double s) {
  SceneOverrides o;
  o.duration_s = s;
  return o;
}
inline const std::string kUavsim = std::string(UAVSIM_BINARY_DIR) + "/uavsim";

// runs `uavsim ARGS`; stderr is merged into out unless stderr_to is given
inline CmdResult run_uavsim(const std::string& args, const std::string& stderr_to = "") {
  return run_shell(kUavsim + " " + args + (stderr_to.empty() ? " 2>&1" : " 2>" + stderr_to));
}

// single-quoted for the shell (test paths hold no quotes)
inline std::string quote(const fs::path& p) {
  std::string q(1, '\'');
  q += p.string();
  q += '\'';
  return q;
}

// scene files are JSON with comments; nlohmann reads them with ignore_comments
inline nlohmann::json read_scene_json(const fs::path& p) {
  return nlohmann::json::parse(read_text(p), nullptr, true, /*ignore_comments=*/true);
}

inline Scene scene_from_json(const nlohmann::json& j, const fs::path& file = "test_scene.json") {
  return parse_scene(j.dump(), file);
}

// two UAVs flying straight at each other (or side by side) with no avoidance: the analytic
// oracle for the collision checks. `lateral_m` offsets b's line from a's.
inline nlohmann::json pass_pair(double dt_s, double speed_mps, double gap_m, double lateral_m,
                                double duration_s = 20) {
  using nlohmann::json;
  return json{{"name", "pair"},
              {"dt_s", dt_s},
              {"duration_s", duration_s},
              {"avoidance", "none"},
              {"airframe", {{"speed_init_mps", speed_mps}}},
              {"mission", {{"cruise_speed_mps", speed_mps}, {"loiter_radius_m", 1000}}},
              {"uavs", json::array({json{{"id", "a"},
                                         {"position_m", {-gap_m / 2, 0, 1000}},
                                         {"yaw_deg", 0},
                                         {"target_m", {40000, 0, 1000}}},
                                    json{{"id", "b"},
                                         {"position_m", {gap_m / 2, lateral_m, 1000}},
                                         {"yaw_deg", 180},
                                         {"target_m", {-40000, lateral_m, 1000}}}})}};
}

}  // namespace uavsim::test
