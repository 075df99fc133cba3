// tests/shipped_scenes.h: the scene files the project ships (scenes/*.json), sorted, for the
// suites that run every one of them (sim scenes, golden hashes).
#pragma once

#include <algorithm>
#include <filesystem>
#include <vector>

namespace uavsim::test {

inline std::vector<std::filesystem::path> shipped_scene_files() {
  std::vector<std::filesystem::path> v;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(UAVSIM_SOURCE_DIR) / "scenes"))
    if (e.is_regular_file() && e.path().extension() == ".json") v.push_back(e.path());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace uavsim::test
