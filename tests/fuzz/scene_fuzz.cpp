// tests/fuzz/scene_fuzz.cpp: libFuzzer target for parse_scene. Any input must either parse into a
// validated Scene or be refused with InputError; any other exception, crash, sanitizer report
// or hang is a bug. Seeded with scenes/*.json (see tools/fuzz).
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "sim/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    // relative heightmap paths resolve against a folder that holds nothing
    const uavsim::Scene s = uavsim::parse_scene(text, "/nonexistent-fuzz-dir/scene.json");
    (void)s.ticks();
  } catch (const uavsim::InputError&) {
    // refused with a message: fine
  } catch (const std::exception& e) {
    std::fprintf(stderr, "parse_scene let a non-InputError escape: %s\n", e.what());
    std::abort();
  }
  return 0;
}
