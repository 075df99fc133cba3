// tests/fuzz/heightmap_fuzz.cpp: libFuzzer target for the heightmap decoder (the one decoder the
// simulator and the renderer share, sim/heightmap.h). Any input must either decode into a
// heightmap whose heights lie in [height_min_m, height_max_m], or be refused with InputError; any
// other exception, crash, sanitizer report or hang is a bug. Seeded with
// tests/fuzz/corpus/heightmap/ (small PNGs of every accepted type; see tools/fuzz).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>

#include "sim/errors.h"
#include "sim/heightmap.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view png(reinterpret_cast<const char*>(data), size);
  try {
    // a small side cap keeps each input fast; the checks are the same at 4096
    const uavsim::Heightmap h = uavsim::decode_heightmap_png(
        png, "fuzz.png", Eigen::Vector2d(0, 0), Eigen::Vector2d(1000, 1000), -10, 100,
        /*max_side=*/512);
    for (double z : h.z_m)
      if (!(z >= -10 && z <= 100)) {
        std::fprintf(stderr, "height %g outside [-10, 100]\n", z);
        std::abort();
      }
  } catch (const uavsim::InputError&) {
    // refused with a message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "decode_heightmap_png let a non-InputError escape: %s\n", e.what());
    std::abort();
  }
  return 0;
}
