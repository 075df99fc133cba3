// Golden trajectory hashes of every shipped scene (label "slow"). A mismatch means a trajectory
// changed: if that was intended (planner tuning), regenerate the file with
//   tools/update-golden BUILD_DIR
// and review the diff of tests/robustness/golden_hashes.json like any other change.
#include <gtest/gtest.h>

#include <algorithm>

#include "helpers.h"
#include "tests/shipped_scenes.h"
#include "sim/runner.h"
#include "sim/sim.h"

namespace uavsim::test {
namespace {

const fs::path kGolden = kSourceDir / "tests/robustness/golden_hashes.json";

std::vector<fs::path> shipped_scenes() { return shipped_scene_files(); }

// the golden file, parsed; a test fails (and says how to make it) when it is missing
nlohmann::json golden_file() {
  EXPECT_TRUE(fs::exists(kGolden))
      << kGolden << " is missing; create it with tools/update-golden BUILD_DIR";
  return fs::exists(kGolden) ? nlohmann::json::parse(read_text(kGolden)) : nlohmann::json::object();
}

TEST(Golden, EveryShippedSceneHasAGoldenHash) {
  const auto root = golden_file();
  ASSERT_TRUE(root.contains("scenes"));
  const auto& golden = root.at("scenes");
  const auto scenes = shipped_scenes();
  ASSERT_FALSE(scenes.empty());
  for (const auto& p : scenes)
    EXPECT_TRUE(golden.contains(p.filename().string()))
        << "scenes/" << p.filename().string()
        << " has no golden hash; run tools/update-golden BUILD_DIR";
  for (auto it = golden.begin(); it != golden.end(); ++it)
    EXPECT_TRUE(fs::exists(kSourceDir / "scenes" / it.key()))
        << "golden hash for scenes/" << it.key()
        << ", which no longer exists; run tools/update-golden";
}

TEST(Golden, ShippedScenesMatchTheirGoldenHashes) {
  const auto root = golden_file();
  ASSERT_TRUE(root.contains("scenes"));
  const auto& golden = root.at("scenes");
  for (const auto& p : shipped_scenes()) {
    const std::string name = p.filename().string();
    if (!golden.contains(name)) continue;  // reported above
    const std::string want = golden.at(name).get<std::string>();
    const std::string got = run_headless(load_scene(p)).trajectory_hash;
    EXPECT_EQ(got, want)
        << "scenes/" << name << ": trajectory hash " << got << ", golden " << want
        << ". If the change is intended, regenerate with tools/update-golden BUILD_DIR "
           "and review the diff.";
  }
}

// The same scenes under other avoidance rules ("SCENE --avoidance RULE": who is whose senior,
// and so the planning levels, differ by rule; tools/update-golden lists them)
TEST(Golden, AvoidanceVariantsMatchTheirGoldenHashes) {
  const auto root = golden_file();
  ASSERT_TRUE(root.contains("avoidance_variants"))
      << kGolden << " has no avoidance_variants; regenerate with tools/update-golden BUILD_DIR";
  const auto& variants = root.at("avoidance_variants");
  ASSERT_GE(variants.size(), 1u);
  for (auto it = variants.begin(); it != variants.end(); ++it) {
    const std::string key = it.key();
    const std::string flag = " --avoidance ";
    const std::size_t at = key.find(flag);
    ASSERT_NE(at, std::string::npos) << "golden variant '" << key << "' is not 'SCENE --avoidance RULE'";
    SceneOverrides ov;
    ov.avoidance = key.substr(at + flag.size());
    const fs::path scene = kSourceDir / "scenes" / key.substr(0, at);
    ASSERT_TRUE(fs::exists(scene)) << key << ": no such scene; run tools/update-golden";
    const std::string got = run_headless(load_scene(scene, ov)).trajectory_hash;
    EXPECT_EQ(got, it.value().get<std::string>())
        << key << ": trajectory hash " << got << ", golden " << it.value().get<std::string>()
        << ". If the change is intended, regenerate with tools/update-golden BUILD_DIR and "
           "review the diff.";
  }
}

}  // namespace
}  // namespace uavsim::test
