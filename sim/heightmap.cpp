#include "sim/heightmap.h"

#include <lodepng.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace uavsim {

bool Heightmap::contains(double x, double y) const {
  return x >= origin_m.x() && x <= origin_m.x() + size_m.x() && y >= origin_m.y() &&
         y <= origin_m.y() + size_m.y();
}

double Heightmap::height_at(double x, double y) const {
  if (!contains(x, y)) return std::numeric_limits<double>::quiet_NaN();
  const double gx = (x - origin_m.x()) / dx(), gy = (y - origin_m.y()) / dy();
  const int ix = std::clamp(static_cast<int>(std::floor(gx)), 0, nx - 2);
  const int iy = std::clamp(static_cast<int>(std::floor(gy)), 0, ny - 2);
  const double u = gx - ix, v = gy - iy;
  const double h00 = at(ix, iy), h10 = at(ix + 1, iy), h01 = at(ix, iy + 1),
               h11 = at(ix + 1, iy + 1);
  if (u + v <= 1.0) return h00 + u * (h10 - h00) + v * (h01 - h00);
  return h11 + (1.0 - u) * (h01 - h11) + (1.0 - v) * (h10 - h11);
}

double Heightmap::max_height() const {
  return z_m.empty() ? height_min_m : *std::max_element(z_m.begin(), z_m.end());
}

Heightmap load_heightmap_png(const std::filesystem::path& file, const Eigen::Vector2d& origin_m,
                             const Eigen::Vector2d& size_m, double hmin, double hmax,
                             int max_side) {
  std::vector<unsigned char> bytes;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw std::runtime_error(file.string() + ": no such file (a PNG heightmap is expected)");
  if (unsigned err = lodepng::load_file(bytes, file.string()))
    throw std::runtime_error(file.string() + ": cannot be read: " + lodepng_error_text(err));
  unsigned w = 0, h = 0;
  {
    // read the header first: refuse huge images before decoding them
    lodepng::State st;
    if (unsigned err = lodepng_inspect(&w, &h, &st, bytes.data(), bytes.size()))
      throw std::runtime_error(file.string() + ": not a valid PNG: " + lodepng_error_text(err));
  }
  if (w < 2 || h < 2)
    throw std::runtime_error(file.string() + ": heightmap is " + std::to_string(w) + "x" +
                             std::to_string(h) + " pixels; at least 2x2 are needed");
  if (static_cast<int>(w) > max_side || static_cast<int>(h) > max_side)
    throw std::runtime_error(file.string() + ": heightmap is " + std::to_string(w) + "x" +
                             std::to_string(h) + " pixels; at most " + std::to_string(max_side) +
                             " on a side are accepted");
  // decode to 16-bit RGBA, which lodepng can convert every PNG type to (palette included; its
  // grey conversion refuses palettes), then require grey pixels
  std::vector<unsigned char> img;
  if (unsigned err = lodepng::decode(img, w, h, bytes, LCT_RGBA, 16))
    throw std::runtime_error(file.string() + ": not a valid PNG: " + lodepng_error_text(err));
  auto channel = [&](std::size_t px, int c) {
    const std::size_t o = 8 * px + 2 * c;  // big-endian 16-bit samples
    return (static_cast<unsigned>(img[o]) << 8) | img[o + 1];
  };
  for (std::size_t px = 0; px < static_cast<std::size_t>(w) * h; ++px) {
    if (channel(px, 0) != channel(px, 1) || channel(px, 0) != channel(px, 2))
      throw std::runtime_error(file.string() + ": pixel (" + std::to_string(px % w) + ", " +
                               std::to_string(px / w) +
                               ") is coloured; a heightmap must be grayscale");
  }
  Heightmap hm;
  hm.nx = static_cast<int>(w);
  hm.ny = static_cast<int>(h);
  hm.origin_m = origin_m;
  hm.size_m = size_m;
  hm.height_min_m = hmin;
  hm.height_max_m = hmax;
  hm.z_m.resize(static_cast<std::size_t>(w) * h);
  for (unsigned row = 0; row < h; ++row) {
    const unsigned iy = h - 1 - row;  // image row 0 is the north edge
    for (unsigned ix = 0; ix < w; ++ix) {
      const unsigned v = channel(static_cast<std::size_t>(row) * w + ix, 0);
      hm.z_m[static_cast<std::size_t>(iy) * w + ix] = hmin + (hmax - hmin) * (v / 65535.0);
    }
  }
  return hm;
}

}  // namespace uavsim
