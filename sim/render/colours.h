// sim/render/colours.h: float colours for OpenGL, from sim/palette.h's 8-bit ones, and the fixed
// colours of sky and ground.
#pragma once

#include <algorithm>
#include <array>

#include "sim/palette.h"

namespace uavsim::render {

struct Rgbf {
  float r, g, b;
};

inline Rgbf to_f(const std::array<unsigned char, 3>& c) {
  return {c[0] / 255.f, c[1] / 255.f, c[2] / 255.f};
}
inline Rgbf to_f(Rgb8 c) { return {c.r / 255.f, c.g / 255.f, c.b / 255.f}; }

// a + (b - a) * u, u clamped to 0..1
inline Rgbf mix(Rgbf a, Rgbf b, double u) {
  const float w = static_cast<float>(std::clamp(u, 0.0, 1.0));
  return {a.r + w * (b.r - a.r), a.g + w * (b.g - a.g), a.b + w * (b.b - a.b)};
}

inline constexpr Rgbf kHorizon{0.80f, 0.86f, 0.92f};  // sky at the horizon, clear colour, fog
inline constexpr Rgbf kZenith{0.28f, 0.48f, 0.80f};
inline constexpr Rgbf kGrass{0.36f, 0.55f, 0.28f};  // flat ground

// terrain colour by normalised height u in 0..1: grass, dry grass, rock, snow
Rgbf height_color(double u);

}  // namespace uavsim::render
