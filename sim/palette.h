// sim/palette.h: the colour of each UAV, shared by frames (sim/render) and plots (tools/plot).
// One table so a UAV is the same colour everywhere; plots read it back from run_scene.json.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

namespace uavsim {

struct Rgb8 {
  std::uint8_t r, g, b;
};

// matplotlib's "tab10" order, with pure red left out: red is reserved for collisions.
inline constexpr std::array<Rgb8, 10> kUavPalette = {{{31, 119, 180},
                                                      {255, 127, 14},
                                                      {44, 160, 44},
                                                      {148, 103, 189},
                                                      {140, 86, 75},
                                                      {227, 119, 194},
                                                      {127, 127, 127},
                                                      {188, 189, 34},
                                                      {23, 190, 207},
                                                      {57, 59, 121}}};
inline constexpr Rgb8 kCollisionRed = {230, 0, 0};

// colour of the UAV at scene index i (cycles past ten)
inline Rgb8 uav_color(std::size_t i) { return kUavPalette[i % kUavPalette.size()]; }

inline std::string to_hex(Rgb8 c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

}  // namespace uavsim
