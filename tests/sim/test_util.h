// tests/sim/test_util.h: small helpers for the sim suites.
#pragma once

#include <lodepng.h>

#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sim/scene.h"
#include "tests/test_support.h"

namespace uavsim::test {

// writes a 16-bit grey PNG whose pixel (col, row) has grey value g(col, row)
inline void write_png16(const std::filesystem::path& file, unsigned w, unsigned h,
                        const std::function<unsigned(unsigned, unsigned)>& g) {
  std::vector<unsigned char> img(2 * w * h);
  for (unsigned r = 0; r < h; ++r)
    for (unsigned c = 0; c < w; ++c) {
      const unsigned v = g(c, r);
      img[2 * (r * w + c)] = static_cast<unsigned char>(v >> 8);
      img[2 * (r * w + c) + 1] = static_cast<unsigned char>(v & 255);
    }
  lodepng::encode(file.string(), img, w, h, LCT_GREY, 16);
}

inline Scene scene_from(const std::string& json, const std::string& name = "test.json") {
  return parse_scene(json, std::filesystem::temp_directory_path() / name);
}

inline std::string source_dir() { return UAVSIM_SOURCE_DIR; }

}  // namespace uavsim::test
