// sim/render/terrain.cpp: sky dome, ground, grid and heightfield display lists.
#include "sim/render/terrain.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "sim/render/colours.h"
#include "sim/render/view_math.h"

namespace uavsim::render {
namespace {

using Eigen::Vector3d;

// smallest 1, 2 or 5 x 10^k that is >= target (> 0)
double nice_step(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * p >= target) return m * p;
  }
  return 10 * p;
}

// a large flat ground at height gz out towards the horizon, centred on mid
void build_ground(const RunTerrain& t, const Vector3d& mid, double ext, double gz, GLuint l) {
  const double half = std::max(250e3, 40 * ext);
  glNewList(l, GL_COMPILE);
  glNormal3d(0, 0, 1);
  // the same colour as the heightfield's lowest ground, so its edge does not show
  const Rgbf gc = t.heightmap ? height_color(0) : kGrass;
  glColor3f(gc.r, gc.g, gc.b);
  // quads that grow geometrically away from the run: fog is computed per vertex, so the
  // ground near the camera needs nearby vertices or it would take the far vertices' haze
  std::vector<double> off = {0};
  for (double d = ext / 8; d < half; d *= 2) off.push_back(d);
  off.push_back(half);
  std::vector<double> xs, ys;
  for (auto it = off.rbegin(); it != off.rend(); ++it) {
    xs.push_back(mid.x() - *it);
    ys.push_back(mid.y() - *it);
  }
  for (std::size_t k = 1; k < off.size(); ++k) {
    xs.push_back(mid.x() + off[k]);
    ys.push_back(mid.y() + off[k]);
  }
  glBegin(GL_QUADS);
  for (std::size_t i = 0; i + 1 < xs.size(); ++i) {
    for (std::size_t j = 0; j + 1 < ys.size(); ++j) {
      glVertex3d(xs[i], ys[j], gz);
      glVertex3d(xs[i + 1], ys[j], gz);
      glVertex3d(xs[i + 1], ys[j + 1], gz);
      glVertex3d(xs[i], ys[j + 1], gz);
    }
  }
  glEnd();
  glEndList();
}

// flat ground: a faint grid (1-2-5 x 10^k m, about 25 cells across the run) so motion and
// depth read even over featureless grass; drawn unlit, over the polygon-offset ground
void build_grid(const RunTerrain& t, const Vector3d& mid, double ext, double gz, GLuint l) {
  glNewList(l, GL_COMPILE);
  if (!t.heightmap) {
    const double step = nice_step(ext / 25);
    const double reach = 3 * ext;
    const double gx0 = std::floor((mid.x() - reach) / step) * step,
                 gy0 = std::floor((mid.y() - reach) / step) * step;
    glColor3f(kGrass.r * 0.82f, kGrass.g * 0.82f, kGrass.b * 0.82f);
    // one segment per cell, for per-vertex fog (see build_ground)
    const int cells = static_cast<int>(std::ceil(2 * reach / step)) + 1;
    glBegin(GL_LINES);
    for (int a = 0; a <= cells; ++a) {
      for (int b = 0; b < cells; ++b) {
        const double u = gx0 + a * step, v0 = gy0 + b * step, v1 = v0 + step;
        glVertex3d(u, v0, gz);
        glVertex3d(u, v1, gz);
        const double w = gy0 + a * step, x0 = gx0 + b * step, x1 = x0 + step;
        glVertex3d(x0, w, gz);
        glVertex3d(x1, w, gz);
      }
    }
    glEnd();
  }
  glEndList();
}

// the heightmap as triangle strips, decimated to at most ~256 vertices a side, coloured by height
void build_heightfield(const RunTerrain& t, GLuint l) {
  glNewList(l, GL_COMPILE);
  if (t.heightmap) {
    const Heightmap& hm = *t.heightmap;
    const std::size_t tw = static_cast<std::size_t>(hm.nx), th = static_cast<std::size_t>(hm.ny);
    const std::size_t stride = std::max<std::size_t>(1, (std::max(tw, th) + 255) / 256);
    std::vector<std::size_t> is, js;
    for (std::size_t i = 0; i < tw; i += stride) is.push_back(i);
    if (is.back() != tw - 1) is.push_back(tw - 1);
    for (std::size_t j = 0; j < th; j += stride) js.push_back(j);
    if (js.back() != th - 1) js.push_back(th - 1);
    const double dx = hm.dx(), dy = hm.dy();
    const auto [hmin_it, hmax_it] = std::minmax_element(hm.z_m.begin(), hm.z_m.end());
    const double hmin = *hmin_it, hspan = std::max(1e-9, *hmax_it - *hmin_it);
    auto hgt = [&](std::size_t i, std::size_t j) { return hm.z_m[j * tw + i]; };
    auto vertex = [&](std::size_t i, std::size_t j) {
      // central-difference normal on the full-resolution grid
      const std::size_t i0 = i > 0 ? i - 1 : i, i1 = i + 1 < tw ? i + 1 : i;
      const std::size_t j0 = j > 0 ? j - 1 : j, j1 = j + 1 < th ? j + 1 : j;
      const double gx = (hgt(i1, j) - hgt(i0, j)) / (double(i1 - i0) * dx);
      const double gy = (hgt(i, j1) - hgt(i, j0)) / (double(j1 - j0) * dy);
      const Vector3d nn = Vector3d(-gx, -gy, 1).normalized();
      const Rgbf c = height_color((hgt(i, j) - hmin) / hspan);
      glColor3f(c.r, c.g, c.b);
      glNormal3d(nn.x(), nn.y(), nn.z());
      glVertex3d(hm.origin_m.x() + double(i) * dx, hm.origin_m.y() + double(j) * dy, hgt(i, j));
    };
    for (std::size_t b = 0; b + 1 < js.size(); ++b) {
      glBegin(GL_TRIANGLE_STRIP);
      for (std::size_t i : is) {
        vertex(i, js[b + 1]);
        vertex(i, js[b]);
      }
      glEnd();
    }
  }
  glEndList();
}

}  // namespace

void build_terrain(const RunTerrain& t, const Vector3d& lo_m, const Vector3d& hi_m,
                   const TerrainLists& lists) {
  // centre and extent of the run; the flat ground sits just under the heightfield, if any
  const Vector3d mid = (lo_m + hi_m) / 2;
  const double ext = std::max({hi_m.x() - lo_m.x(), hi_m.y() - lo_m.y(), 1000.0});
  const double gz = t.heightmap ? t.min_z_m() - 2.0 : t.ground_z_m;
  build_ground(t, mid, ext, gz, lists.ground);
  build_grid(t, mid, ext, gz, lists.grid);
  build_heightfield(t, lists.heightfield);
}

void build_sky(GLuint l) {
  // unit sphere with colours by elevation, drawn around the eye without depth writes
  glNewList(l, GL_COMPILE);
  const int lat = 24, lon = 32;
  auto color = [](double el) {
    return el <= 0 ? kHorizon : mix(kHorizon, kZenith, std::pow(el / (kPi / 2), 0.6));
  };
  for (int i = 0; i < lat; ++i) {
    const double e0 = kPi * i / lat - kPi / 2, e1 = kPi * (i + 1) / lat - kPi / 2;
    glBegin(GL_QUAD_STRIP);
    for (int j = 0; j <= lon; ++j) {
      const double a = 2 * kPi * j / lon;
      for (double e : {e1, e0}) {
        const Rgbf c = color(e);
        glColor3f(c.r, c.g, c.b);
        glVertex3d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      }
    }
    glEnd();
  }
  glEndList();
}

}  // namespace uavsim::render
