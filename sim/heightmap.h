// sim/heightmap.h: terrain from a grayscale PNG, and its exact height (Bullet's triangulation).
#pragma once

#include <Eigen/Core>
#include <filesystem>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace uavsim {

// A regular height grid. Sample (ix, iy) lies at origin + (ix * dx, iy * dy); iy = 0 is the
// SOUTH edge, which is the PNG's bottom row (image row 0 is the north edge, as on a map).
struct Heightmap {
  int nx = 0, ny = 0;
  Eigen::Vector2d origin_m = Eigen::Vector2d::Zero();  // south-west corner
  Eigen::Vector2d size_m = Eigen::Vector2d::Zero();    // extent east and north
  double height_min_m = 0.0, height_max_m = 0.0;       // grey 0 and grey max map to these
  std::vector<double> z_m;                             // z_m[iy * nx + ix]

  double dx() const { return size_m.x() / (nx - 1); }
  double dy() const { return size_m.y() / (ny - 1); }
  double at(int ix, int iy) const { return z_m[static_cast<std::size_t>(iy) * nx + ix]; }
  bool contains(double x_m, double y_m) const;
  // Terrain height at (x, y), interpolated on the same two triangles per cell that Bullet's
  // btHeightfieldTerrainShape uses by default (diagonal from (ix+1, iy) to (ix, iy+1)), so it
  // equals what a ray test finds. Outside the grid: NaN.
  double height_at(double x_m, double y_m) const;
  double max_height() const;
};

// Decodes a grayscale PNG (any bit depth; grey, grey+alpha, or palette/RGB whose pixels are grey)
// into a heightmap. Throws InputError (a std::runtime_error) naming the file and what is wrong:
// missing, not a regular file (sim/input_file.h), not a PNG, coloured pixels, too small, larger
// than max_side pixels on a side. The header (signature and IHDR, 33 bytes) is read and checked
// before the file is read whole, and the file may be at most max_heightmap_file_bytes(max_side).
// Peak memory is the file plus at most about 40 bytes a pixel (16 for grey images).
Heightmap load_heightmap_png(const std::filesystem::path& file, const Eigen::Vector2d& origin_m,
                             const Eigen::Vector2d& size_m, double height_min_m,
                             double height_max_m, int max_side = 4096);
// The same from a PNG in memory; `name` is used in messages (the fuzz target's entry).
Heightmap decode_heightmap_png(std::string_view png_bytes, const std::string& name,
                               const Eigen::Vector2d& origin_m, const Eigen::Vector2d& size_m,
                               double height_min_m, double height_max_m, int max_side = 4096);
// the largest heightmap file accepted for max_side (a max_side^2 16-bit RGBA PNG, uncompressed)
std::uintmax_t max_heightmap_file_bytes(int max_side = 4096);

}  // namespace uavsim
