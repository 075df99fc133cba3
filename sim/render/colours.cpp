// sim/render/colours.cpp: the terrain's height colour ramp.
#include "sim/render/colours.h"

namespace uavsim::render {

Rgbf height_color(double u) {
  static constexpr std::array<Rgbf, 4> stops = {
      {{0.30f, 0.52f, 0.25f}, {0.58f, 0.55f, 0.32f}, {0.52f, 0.47f, 0.43f}, {0.95f, 0.95f, 0.97f}}};
  static constexpr std::array<double, 4> at = {0.0, 0.5, 0.82, 1.0};
  u = std::clamp(u, 0.0, 1.0);
  for (std::size_t k = 1; k < stops.size(); ++k) {
    if (u <= at[k]) return mix(stops[k - 1], stops[k], (u - at[k - 1]) / (at[k] - at[k - 1]));
  }
  return stops.back();
}

}  // namespace uavsim::render
