// sim/render/frame_renderer.cpp: the OSMesa scene: sky, terrain, obstacles, trails, markers,
// airplanes, collision spheres, and a FreeType caption composited on the CPU.
#include "sim/render/frame_renderer.h"

#include <GL/gl.h>
#include <GL/osmesa.h>
#include <ft2build.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include FT_FREETYPE_H

#include <Eigen/Geometry>

#include "sim/palette.h"

namespace uavsim::render {
namespace {

using Eigen::Matrix4d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::Vector4d;
constexpr double kPi = std::numbers::pi;

// ---- camera matrices (column-major, as glLoadMatrixd wants) ----

Matrix4d look_at(const Vector3d& eye, const Vector3d& center, const Vector3d& up) {
  const Vector3d f = (center - eye).normalized();
  Vector3d s = f.cross(up);
  // looking straight along up: pick any perpendicular
  if (s.squaredNorm() < 1e-12) s = f.unitOrthogonal();
  s.normalize();
  const Vector3d u = s.cross(f);
  Matrix4d m = Matrix4d::Identity();
  m.row(0) << s.transpose(), -s.dot(eye);
  m.row(1) << u.transpose(), -u.dot(eye);
  m.row(2) << -f.transpose(), f.dot(eye);
  return m;
}

Matrix4d perspective(double fovy_rad, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(fovy_rad / 2);
  Matrix4d m = Matrix4d::Zero();
  m(0, 0) = t / aspect;
  m(1, 1) = t;
  m(2, 2) = (f + n) / (n - f);
  m(2, 3) = 2 * f * n / (n - f);
  m(3, 2) = -1;
  return m;
}

Matrix4d ortho(double l, double r, double b, double t, double n, double f) {
  Matrix4d m = Matrix4d::Identity();
  m(0, 0) = 2 / (r - l);
  m(1, 1) = 2 / (t - b);
  m(2, 2) = -2 / (f - n);
  m(0, 3) = -(r + l) / (r - l);
  m(1, 3) = -(t + b) / (t - b);
  m(2, 3) = -(f + n) / (f - n);
  return m;
}

// body frame (x forward, y left, z up) -> world, from pitch and yaw (see trajectory.csv docs)
Eigen::Matrix3d attitude(double pitch_rad, double yaw_rad) {
  const double cp = std::cos(pitch_rad), sp = std::sin(pitch_rad);
  const double cy = std::cos(yaw_rad), sy = std::sin(yaw_rad);
  const Vector3d fwd(cp * cy, cp * sy, sp);
  const Vector3d left(-sy, cy, 0);
  Eigen::Matrix3d r;
  r.col(0) = fwd;
  r.col(1) = left;
  r.col(2) = fwd.cross(left);
  return r;
}

// ---- small mesh builders, compiled into display lists ----

struct Mesh {
  std::vector<Vector3d> pos, nrm;
  void tri(const Vector3d& a, const Vector3d& b, const Vector3d& c) {
    Vector3d n = (b - a).cross(c - a);
    if (n.squaredNorm() > 0) n.normalize();
    for (const Vector3d* p : {&a, &b, &c}) {
      pos.push_back(*p);
      nrm.push_back(n);
    }
  }
  void quad(const Vector3d& a, const Vector3d& b, const Vector3d& c, const Vector3d& d) {
    tri(a, b, c);
    tri(a, c, d);
  }
  // a flat plate: quad a b c d (counter-clockwise seen from +thick) extruded by +-thick/2
  void slab(const std::array<Vector3d, 4>& q, const Vector3d& thick) {
    std::array<Vector3d, 4> t, b;
    for (int i = 0; i < 4; ++i) {
      t[i] = q[i] + thick / 2;
      b[i] = q[i] - thick / 2;
    }
    quad(t[0], t[1], t[2], t[3]);
    quad(b[3], b[2], b[1], b[0]);
    for (int i = 0; i < 4; ++i) {
      const int j = (i + 1) % 4;
      quad(b[i], b[j], t[j], t[i]);
    }
  }
  void draw() const {
    glBegin(GL_TRIANGLES);
    for (std::size_t i = 0; i < pos.size(); ++i) {
      glNormal3d(nrm[i].x(), nrm[i].y(), nrm[i].z());
      glVertex3d(pos[i].x(), pos[i].y(), pos[i].z());
    }
    glEnd();
  }
};

// fixed-wing airplane, wingspan 1, centred on the wing; x forward, y left, z up
Mesh airplane_mesh() {
  Mesh m;
  const double fw = 0.05;  // fuselage half width
  // fuselage box and a pointed nose
  m.slab({Vector3d(-0.5, -fw, 0), Vector3d(0.36, -fw, 0), Vector3d(0.36, fw, 0),
          Vector3d(-0.5, fw, 0)},
         Vector3d(0, 0, 2 * fw));
  const Vector3d nose(0.58, 0, 0);
  const Vector3d a(0.36, -fw, -fw), b(0.36, fw, -fw), c(0.36, fw, fw), d(0.36, -fw, fw);
  m.tri(a, nose, d);
  m.tri(d, nose, c);
  m.tri(c, nose, b);
  m.tri(b, nose, a);
  // swept main wing, one plate a side
  m.slab({Vector3d(-0.14, 0, 0.01), Vector3d(-0.13, -0.5, 0.01), Vector3d(0.06, -0.5, 0.01),
          Vector3d(0.16, 0, 0.01)},
         Vector3d(0, 0, 0.025));
  m.slab({Vector3d(-0.14, 0, 0.01), Vector3d(0.16, 0, 0.01), Vector3d(0.06, 0.5, 0.01),
          Vector3d(-0.13, 0.5, 0.01)},
         Vector3d(0, 0, 0.025));
  // horizontal tail
  m.slab({Vector3d(-0.52, -0.2, 0.02), Vector3d(-0.43, -0.2, 0.02), Vector3d(-0.43, 0.2, 0.02),
          Vector3d(-0.52, 0.2, 0.02)},
         Vector3d(0, 0, 0.02));
  // vertical fin (plate in the x-z plane)
  m.slab({Vector3d(-0.5, 0, fw), Vector3d(-0.36, 0, fw), Vector3d(-0.46, 0, 0.24),
          Vector3d(-0.52, 0, 0.24)},
         Vector3d(0, 0.02, 0));
  return m;
}

Mesh sphere_mesh(int lat = 14, int lon = 24) {
  Mesh m;
  auto p = [&](int i, int j) {
    const double th = kPi * i / lat - kPi / 2, ph = 2 * kPi * j / lon;
    return Vector3d(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th));
  };
  for (int i = 0; i < lat; ++i) {
    for (int j = 0; j < lon; ++j) {
      const Vector3d a = p(i, j), b = p(i, j + 1), c = p(i + 1, j + 1), d = p(i + 1, j);
      // smooth normals: the position on the unit sphere
      for (const Vector3d* v : {&a, &b, &c, &a, &c, &d}) {
        m.pos.push_back(*v);
        m.nrm.push_back(*v);
      }
    }
  }
  return m;
}

Mesh cylinder_mesh(int seg = 32) {  // radius 1, z in 0..1
  Mesh m;
  for (int j = 0; j < seg; ++j) {
    const double a0 = 2 * kPi * j / seg, a1 = 2 * kPi * (j + 1) / seg;
    const Vector3d p0(std::cos(a0), std::sin(a0), 0), p1(std::cos(a1), std::sin(a1), 0);
    const Vector3d z(0, 0, 1);
    for (const Vector3d& v : {p0, p1, Vector3d(p1 + z), p0, Vector3d(p1 + z), Vector3d(p0 + z)}) {
      m.pos.push_back(v);
      m.nrm.push_back(Vector3d(v.x(), v.y(), 0));
    }
    m.tri(z, p0 + z, p1 + z);
    m.tri(Vector3d::Zero(), p1, p0);
  }
  return m;
}

Mesh box_mesh() {  // unit half extents
  Mesh m;
  m.slab({Vector3d(-1, -1, 0), Vector3d(1, -1, 0), Vector3d(1, 1, 0), Vector3d(-1, 1, 0)},
         Vector3d(0, 0, 2));
  return m;
}

// ---- colours ----

struct Rgbf {
  float r, g, b;
};
Rgbf to_f(const std::array<unsigned char, 3>& c) {
  return {c[0] / 255.f, c[1] / 255.f, c[2] / 255.f};
}
Rgbf to_f(Rgb8 c) { return {c.r / 255.f, c.g / 255.f, c.b / 255.f}; }
Rgbf mix(Rgbf a, Rgbf b, double u) {
  const float w = static_cast<float>(std::clamp(u, 0.0, 1.0));
  return {a.r + w * (b.r - a.r), a.g + w * (b.g - a.g), a.b + w * (b.b - a.b)};
}

constexpr Rgbf kHorizon{0.80f, 0.86f, 0.92f};
constexpr Rgbf kZenith{0.28f, 0.48f, 0.80f};
constexpr Rgbf kGrass{0.36f, 0.55f, 0.28f};

// terrain colour by normalised height u in 0..1: grass, dry grass, rock, snow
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

// smallest 1, 2 or 5 x 10^k that is >= target (> 0)
double nice_step(double target) {
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {1.0, 2.0, 5.0}) {
    if (m * p >= target) return m * p;
  }
  return 10 * p;
}

// ---- 1-d smoothing on a regular grid ----

// gaussian-weighted average of v with sigma in samples, truncated at +-3 sigma, renormalised at the
// ends
template <class T>
std::vector<T> gaussian_smooth(const std::vector<T>& v, double sigma) {
  const int w = static_cast<int>(std::ceil(3 * sigma));
  std::vector<double> k(2 * w + 1);
  for (int i = -w; i <= w; ++i) k[i + w] = std::exp(-0.5 * i * i / (sigma * sigma));
  std::vector<T> out(v.size());
  const int n = static_cast<int>(v.size());
  for (int i = 0; i < n; ++i) {
    T acc = v[i] * 0.0;
    double ws = 0;
    for (int d = -w; d <= w; ++d) {
      const int j = i + d;
      if (j < 0 || j >= n) continue;
      acc = acc + v[j] * k[d + w];
      ws += k[d + w];
    }
    out[i] = acc * (1.0 / ws);
  }
  return out;
}

// ---- the caption font ----

struct Glyph {
  int w = 0, h = 0, left = 0, top = 0, advance = 0;
  std::vector<unsigned char> a;  // coverage, w*h
};

}  // namespace

struct FrameRenderer::Impl {
  const RunData& run;
  RenderOptions opts;
  int W, H;
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> fb;  // OSMesa's colour buffer, bottom row first

  // display lists
  GLuint list_base = 0;
  GLuint l_plane = 0, l_sphere = 0, l_cyl = 0, l_box = 0, l_terrain = 0, l_ground = 0, l_sky = 0,
         l_grid = 0;

  // camera keys every kKeyDt_s: smoothed centre and containing radius, smoothed lead heading
  static constexpr double kKeyDt_s = 0.5;
  std::vector<Vector3d> key_center_m;
  std::vector<double> key_radius_m;
  std::vector<Vector2d> key_heading;

  // scene bounds (everything drawn), for the top camera and the ground extent
  Vector3d lo_m, hi_m;
  double ground_z_m = 0;

  // per-frame state
  Matrix4d view = Matrix4d::Identity(), proj = Matrix4d::Identity();
  Vector3d eye_m = Vector3d::Zero();
  bool ortho_cam = false;
  double fovy_rad = 55.0 * kPi / 180;
  std::vector<TrajectorySample> now;
  std::vector<std::pair<std::size_t, std::size_t>> colliding;
  std::vector<bool> in_collision;

  // font
  FT_Library ft = nullptr;
  FT_Face face = nullptr;
  std::array<Glyph, 128> glyphs;
  int line_h = 0, ascent = 0;

  Impl(const RunData& r, const RenderOptions& o) : run(r), opts(o), W(o.width), H(o.height) {}

  ~Impl() {
    if (face) FT_Done_Face(face);
    if (ft) FT_Done_FreeType(ft);
    if (ctx) {
      OSMesaMakeCurrent(ctx, fb.data(), GL_UNSIGNED_BYTE, W, H);
      if (list_base) glDeleteLists(list_base, 8);
      OSMesaDestroyContext(ctx);
    }
  }

  void make_current() {
    if (!OSMesaMakeCurrent(ctx, fb.data(), GL_UNSIGNED_BYTE, W, H)) {
      throw std::runtime_error("OSMesaMakeCurrent failed");
    }
  }

  void init_font() {
    if (FT_Init_FreeType(&ft)) throw std::runtime_error("FreeType initialisation failed");
    if (FT_New_Face(ft, opts.font_path.c_str(), 0, &face)) {
      throw InputError(opts.font_path.string() + ": cannot load font (FreeType)");
    }
    const int px = std::clamp(H / 32, 11, 64);
    FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px));
    ascent = static_cast<int>(face->size->metrics.ascender >> 6);
    line_h = static_cast<int>(face->size->metrics.height >> 6);
    for (int c = 32; c < 127; ++c) {
      if (FT_Load_Char(face, static_cast<FT_ULong>(c), FT_LOAD_RENDER)) continue;
      const FT_GlyphSlot g = face->glyph;
      Glyph& gl = glyphs[c];
      gl.w = static_cast<int>(g->bitmap.width);
      gl.h = static_cast<int>(g->bitmap.rows);
      gl.left = g->bitmap_left;
      gl.top = g->bitmap_top;
      gl.advance = static_cast<int>(g->advance.x >> 6);
      gl.a.resize(std::size_t(gl.w) * gl.h);
      for (int y = 0; y < gl.h; ++y) {
        for (int x = 0; x < gl.w; ++x)
          gl.a[y * gl.w + x] = g->bitmap.buffer[y * g->bitmap.pitch + x];
      }
    }
  }

  void init_gl() {
    fb.assign(std::size_t(W) * H * 4, 0);
    ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!ctx) throw std::runtime_error("OSMesaCreateContextExt failed");
    make_current();
    list_base = glGenLists(8);
    l_plane = list_base;
    l_sphere = list_base + 1;
    l_cyl = list_base + 2;
    l_box = list_base + 3;
    l_terrain = list_base + 4;
    l_ground = list_base + 5;
    l_sky = list_base + 6;
    l_grid = list_base + 7;
    auto compile = [](GLuint l, const Mesh& m) {
      glNewList(l, GL_COMPILE);
      m.draw();
      glEndList();
    };
    compile(l_plane, airplane_mesh());
    compile(l_sphere, sphere_mesh());
    compile(l_cyl, cylinder_mesh());
    compile(l_box, box_mesh());
    build_terrain();
    build_sky();
  }

  void build_sky() {
    // unit sphere with colours by elevation, drawn around the eye without depth writes
    glNewList(l_sky, GL_COMPILE);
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

  void build_terrain() {
    const RunTerrain& t = run.terrain;
    const Vector3d mid = (lo_m + hi_m) / 2;
    const double ext = std::max({hi_m.x() - lo_m.x(), hi_m.y() - lo_m.y(), 1000.0});
    // a large flat ground out towards the horizon (under the heightfield, if any)
    const double half = std::max(250e3, 40 * ext);
    const double gz = t.heightmap ? t.min_z_m() - 2.0 : t.ground_z_m;
    glNewList(l_ground, GL_COMPILE);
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

    // flat ground: a faint grid (1-2-5 x 10^k m, about 25 cells across the run) so motion and
    // depth read even over featureless grass; drawn unlit, over the polygon-offset ground
    glNewList(l_grid, GL_COMPILE);
    if (!t.heightmap) {
      const double step = nice_step(ext / 25);
      const double reach = 3 * ext;
      const double gx0 = std::floor((mid.x() - reach) / step) * step,
                   gy0 = std::floor((mid.y() - reach) / step) * step;
      glColor3f(kGrass.r * 0.82f, kGrass.g * 0.82f, kGrass.b * 0.82f);
      // one segment per cell, for per-vertex fog (see the ground above)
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

    glNewList(l_terrain, GL_COMPILE);
    if (t.heightmap) {
      const Heightmap& hm = *t.heightmap;
      const std::size_t tw = static_cast<std::size_t>(hm.nx), th = static_cast<std::size_t>(hm.ny);
      // decimate to at most ~256 vertices a side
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

  void compute_bounds() {
    lo_m = Vector3d::Constant(1e300);
    hi_m = Vector3d::Constant(-1e300);
    auto add = [&](const Vector3d& p) {
      lo_m = lo_m.cwiseMin(p);
      hi_m = hi_m.cwiseMax(p);
    };
    for (const TrajectorySample& s : run.samples) add(s.pos_m);
    for (const RunUav& u : run.uavs) {
      add(u.start_m);
      if (u.target_m) add(*u.target_m);
    }
    for (const Vector3d& w : run.waypoints_m) add(w);
    if (run.disperse_point_m) add(*run.disperse_point_m);
    ground_z_m = run.terrain.min_z_m();
  }

  void compute_camera_keys() {
    const double t0 = run.t_begin_s(), t1 = run.t_end_s();
    const std::size_t nk = static_cast<std::size_t>(std::ceil((t1 - t0) / kKeyDt_s)) + 1;
    std::vector<std::vector<Vector3d>> pos(nk);
    std::vector<Vector3d> centroid(nk);
    std::vector<Vector2d> heading(nk);
    std::vector<TrajectorySample> s;
    for (std::size_t k = 0; k < nk; ++k) {
      sample_at(run, std::min(t1, t0 + k * kKeyDt_s), s);
      Vector3d c = Vector3d::Zero();
      for (const TrajectorySample& u : s) {
        pos[k].push_back(u.pos_m);
        c += u.pos_m;
      }
      centroid[k] = c / double(s.size());
      heading[k] = Vector2d(std::cos(s[0].yaw_rad), std::sin(s[0].yaw_rad));
    }
    // framing: a 3 s gaussian on the centroid; the radius is the sliding maximum (over the whole
    // kernel support) of the distance each UAV has from the smoothed centre, then smoothed the
    // same way. every weight then sits on a value >= the true need, so nobody leaves the sphere.
    const double sigma = 3.0 / kKeyDt_s;
    key_center_m = gaussian_smooth(centroid, sigma);
    std::vector<double> need(nk);
    for (std::size_t k = 0; k < nk; ++k) {
      double r = 0;
      for (const Vector3d& p : pos[k]) r = std::max(r, (p - key_center_m[k]).norm());
      need[k] = r;
    }
    const int w = static_cast<int>(std::ceil(3 * sigma));
    std::vector<double> slide(nk);
    for (int k = 0; k < int(nk); ++k) {
      double m = 0;
      for (int j = std::max(0, k - w); j <= std::min(int(nk) - 1, k + w); ++j)
        m = std::max(m, need[j]);
      slide[k] = m;
    }
    key_radius_m = gaussian_smooth(slide, sigma);
    key_heading = gaussian_smooth(heading, 1.5 / kKeyDt_s);
  }

  template <class T>
  T key_at(const std::vector<T>& keys, double t_s) const {
    const double u = std::clamp((t_s - run.t_begin_s()) / kKeyDt_s, 0.0, double(keys.size() - 1));
    const std::size_t k = std::min(static_cast<std::size_t>(u), keys.size() - 1);
    if (k + 1 >= keys.size()) return keys.back();
    const double f = u - double(k);
    return keys[k] * (1 - f) + keys[k + 1] * f;
  }

  // ---- per frame ----

  double fog_start_m = 0, fog_end_m = 0;
  double sky_scale_m = 1000;  // sky dome radius: between the near and far planes

  void setup_camera(double t_s) {
    const double aspect = double(W) / H;
    ortho_cam = opts.camera == "top";
    const Vector3d z(0, 0, 1);
    if (ortho_cam) {
      // plan view, north up, framing the whole run once (like the paper's figures)
      const Vector3d mid = (lo_m + hi_m) / 2;
      double rmax = 0;
      for (const RunUav& u : run.uavs) rmax = std::max(rmax, u.collision_radius_m);
      double hw = (hi_m.x() - lo_m.x()) / 2 * 1.08 + rmax + 20;
      double hh = (hi_m.y() - lo_m.y()) / 2 * 1.08 + rmax + 20;
      if (hw / hh > aspect)
        hh = hw / aspect;
      else
        hw = hh * aspect;
      const double top_z = std::max(hi_m.z(), ground_z_m) + 1000;
      const double zmin = ground_z_m - 10;
      eye_m = Vector3d(mid.x(), mid.y(), top_z);
      view = look_at(eye_m, Vector3d(mid.x(), mid.y(), zmin), Vector3d(0, 1, 0));
      proj = ortho(-hw, hw, -hh, hh, 1.0, top_z - zmin + 1000);
      fog_start_m = fog_end_m = 0;
      return;
    }
    const double half_min = std::min(fovy_rad / 2, std::atan(std::tan(fovy_rad / 2) * aspect));
    Vector3d center;
    double dist;
    if (opts.camera == "chase") {
      const Vector3d lead = now[0].pos_m;
      Vector2d h = key_at(key_heading, t_s);
      if (h.norm() < 1e-6) h = Vector2d(std::cos(now[0].yaw_rad), std::sin(now[0].yaw_rad));
      h.normalize();
      const Vector3d fwd(h.x(), h.y(), 0);
      eye_m = lead - 480.0 * fwd + 150.0 * z;
      center = lead + 150.0 * fwd;
      dist = 500;
    } else {
      center = key_at(key_center_m, t_s);
      const double r = std::max(150.0, key_at(key_radius_m, t_s) * 1.1 + 60);
      dist = r / std::sin(half_min);
      // elevation below half the vertical fov keeps the horizon in view
      const double el = 18.0 * kPi / 180;
      double az = -110.0 * kPi / 180;  // from the south-south-west
      if (opts.camera == "orbit") az += 2 * kPi * (t_s - run.t_begin_s()) / 60.0;
      eye_m = center + dist * Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                       std::sin(el));
      // keep the eye above the ground
      eye_m.z() = std::max(eye_m.z(), ground_z_m + 20);
    }
    view = look_at(eye_m, center, z);
    const double near_m = std::max(2.0, 0.01 * dist);
    sky_scale_m = 20 * near_m;
    proj = perspective(fovy_rad, aspect, near_m, 600e3);
    fog_start_m = dist * 2 + 2000;
    fog_end_m = std::max(60e3, fog_start_m * 6);
  }

  // metres per pixel at world point p (for constant-size airplane icons)
  double m_per_px(const Vector3d& p) const {
    if (ortho_cam) return 2.0 / (proj(1, 1) * H);
    const double depth = std::max(1.0, -(view * p.homogeneous()).z());
    return 2 * depth * std::tan(fovy_rad / 2) / H;
  }

  std::optional<Vector2d> project(const Vector3d& p) const {
    const Vector4d c = proj * view * p.homogeneous();
    if (c.w() <= 0) return std::nullopt;
    const Vector3d ndc = c.head<3>() / c.w();
    if (ndc.z() < -1 || ndc.z() > 1) return std::nullopt;
    return Vector2d((ndc.x() + 1) / 2 * W, (1 - ndc.y()) / 2 * H);
  }

  void set_color(Rgbf c, float a = 1) { glColor4f(c.r, c.g, c.b, a); }

  Rgbf uav_rgb(std::size_t i) const {
    return in_collision[i] ? to_f(kCollisionRed) : to_f(run.uavs[i].rgb);
  }

  void draw_trails(double t_s) {
    if (opts.trail_s <= 0) return;
    const auto& ts = run.t_s;
    const std::size_t a = static_cast<std::size_t>(
        std::lower_bound(ts.begin(), ts.end(), t_s - opts.trail_s) - ts.begin());
    const std::size_t b =
        static_cast<std::size_t>(std::upper_bound(ts.begin(), ts.end(), t_s) - ts.begin());
    glLineWidth(std::max(1.5f, H / 300.f));
    for (std::size_t i = 0; i < run.uav_count(); ++i) {
      const Rgbf c = to_f(run.uavs[i].rgb);
      glBegin(GL_LINE_STRIP);
      for (std::size_t k = a; k < b; ++k) {
        // fade the tail out
        const float age = static_cast<float>((t_s - ts[k]) / opts.trail_s);
        set_color(c, 1.0f - 0.8f * age);
        const Vector3d& p = run.at(k, i).pos_m;
        glVertex3d(p.x(), p.y(), p.z());
      }
      set_color(c, 1.0f);
      glVertex3d(now[i].pos_m.x(), now[i].pos_m.y(), now[i].pos_m.z());
      glEnd();
    }
  }

  // 2-d shapes at projected points, in window pixels (y up for GL)
  enum class Shape { kCircle, kSquare, kTriangle, kDiamond, kPlus };
  void marker(const Vector3d& p, Shape s, Rgbf c, double size_px) {
    const auto q = project(p);
    if (!q) return;
    const double x = q->x(), y = H - q->y();
    auto outline = [&](GLenum mode, float width, Rgbf col) {
      glLineWidth(width);
      set_color(col);
      glBegin(mode);
      switch (s) {
        case Shape::kCircle:
          for (int k = 0; k < 24; ++k) {
            const double a = 2 * kPi * k / 24;
            glVertex2d(x + size_px * std::cos(a), y + size_px * std::sin(a));
          }
          break;
        case Shape::kSquare:
          glVertex2d(x - size_px, y - size_px);
          glVertex2d(x + size_px, y - size_px);
          glVertex2d(x + size_px, y + size_px);
          glVertex2d(x - size_px, y + size_px);
          break;
        case Shape::kTriangle:
          glVertex2d(x, y + size_px * 1.1);
          glVertex2d(x - size_px, y - size_px * 0.75);
          glVertex2d(x + size_px, y - size_px * 0.75);
          break;
        case Shape::kDiamond:
          glVertex2d(x, y + size_px);
          glVertex2d(x + size_px, y);
          glVertex2d(x, y - size_px);
          glVertex2d(x - size_px, y);
          break;
        case Shape::kPlus:
          break;
      }
      glEnd();
      if (s == Shape::kPlus) {
        glBegin(GL_LINES);
        glVertex2d(x - size_px, y);
        glVertex2d(x + size_px, y);
        glVertex2d(x, y - size_px);
        glVertex2d(x, y + size_px);
        glEnd();
      }
    };
    const float lw = std::max(1.5f, H / 320.f);
    const GLenum mode = s == Shape::kPlus ? GL_LINES : GL_LINE_LOOP;
    outline(mode, lw + 2, Rgbf{0.08f, 0.08f, 0.08f});  // dark halo for contrast
    outline(mode, lw, c);
  }

  void draw_markers() {
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(0, W, 0, H, -1, 1);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    const double s = std::max(4.0, H / 70.0);
    for (const Vector3d& w : run.waypoints_m)
      marker(w, Shape::kPlus, Rgbf{0.95f, 0.95f, 0.95f}, s * 0.8);
    if (run.disperse_point_m) marker(*run.disperse_point_m, Shape::kSquare, Rgbf{1, 1, 1}, s);
    for (std::size_t i = 0; i < run.uav_count(); ++i) {
      const RunUav& u = run.uavs[i];
      const Rgbf c = to_f(u.rgb);
      marker(u.start_m, Shape::kCircle, c, s);
      if (u.target_m) marker(*u.target_m, Shape::kTriangle, c, s);
      const Phase ph = now[i].phase;
      if (u.role == "wingman" && (ph == Phase::kAssemble || ph == Phase::kFormation)) {
        marker(now[i].target_m, Shape::kDiamond, c, s * 0.6);
      }
    }
  }

  void draw_planes() {
    // icon wingspan on screen: bigger in the chase view, where the lead is close
    const double span_px = std::max(14.0, opts.camera == "chase" ? H / 8.0 : H / 17.0);
    for (std::size_t i = 0; i < run.uav_count(); ++i) {
      const TrajectorySample& u = now[i];
      const double scale = std::max(12.0, span_px * m_per_px(u.pos_m));
      const Eigen::Matrix3d r = attitude(u.pitch_rad, u.yaw_rad);
      Matrix4d m = Matrix4d::Identity();
      m.topLeftCorner<3, 3>() = r * scale;
      m.topRightCorner<3, 1>() = u.pos_m;
      glPushMatrix();
      glMultMatrixd(m.data());
      set_color(uav_rgb(i));
      glCallList(l_plane);
      glPopMatrix();
    }
  }

  void draw_obstacles() {
    glColor3f(0.62f, 0.62f, 0.66f);
    for (const Obstacle& o : run.obstacles) {
      glPushMatrix();
      glTranslated(o.center_m.x(), o.center_m.y(),
                   o.type == Obstacle::Type::kCylinder ? o.z_min_m : o.center_m.z());
      switch (o.type) {
        case Obstacle::Type::kSphere:
          glScaled(o.radius_m, o.radius_m, o.radius_m);
          glCallList(l_sphere);
          break;
        case Obstacle::Type::kBox:
          glScaled(o.half_extents_m.x(), o.half_extents_m.y(), o.half_extents_m.z());
          glCallList(l_box);
          break;
        case Obstacle::Type::kCylinder:
          glScaled(o.radius_m, o.radius_m, std::max(1e-3, o.z_max_m - o.z_min_m));
          glCallList(l_cyl);
          break;
      }
      glPopMatrix();
    }
  }

  void draw_spheres() {
    glDepthMask(GL_FALSE);
    for (std::size_t i = 0; i < run.uav_count(); ++i) {
      const double r = run.uavs[i].collision_radius_m;
      glPushMatrix();
      glTranslated(now[i].pos_m.x(), now[i].pos_m.y(), now[i].pos_m.z());
      glScaled(r, r, r);
      set_color(uav_rgb(i), in_collision[i] ? 0.35f : 0.22f);
      glCallList(l_sphere);
      glPopMatrix();
    }
    glDepthMask(GL_TRUE);
  }

  // the pairs in a collision episode at t_s, as the simulator recorded them in events.jsonl (its
  // continuous-time test, not a distance between interpolated samples)
  void find_collisions(double t_s, double& min_sep_m) {
    colliding.clear();
    in_collision.assign(run.uav_count(), false);
    for (const CollisionEpisode& c : run.collisions) {
      if (!(c.t_begin_s <= t_s && (t_s < c.t_end_s || c.t_end_s == run.t_end_s()))) continue;
      in_collision[static_cast<std::size_t>(c.uav_a)] = true;
      if (c.kind != CollisionEpisode::Kind::kUav) continue;
      in_collision[static_cast<std::size_t>(c.uav_b)] = true;
      colliding.emplace_back(c.uav_a, c.uav_b);
    }
    std::sort(colliding.begin(), colliding.end());
    colliding.erase(std::unique(colliding.begin(), colliding.end()), colliding.end());
    min_sep_m = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < run.uav_count(); ++i)
      for (std::size_t j = i + 1; j < run.uav_count(); ++j)
        min_sep_m = std::min(min_sep_m, (now[i].pos_m - now[j].pos_m).norm());
  }

  // ---- caption, composited on the finished (top-down) image ----

  int text_width(const std::string& s) const {
    int w = 0;
    for (unsigned char c : s) w += c < 128 ? glyphs[c].advance : 0;
    return w;
  }

  void draw_text(Image& img, int x, int baseline, const std::string& s, Rgb8 col) const {
    for (unsigned char ch : s) {
      if (ch >= 128) continue;
      const Glyph& g = glyphs[ch];
      for (int gy = 0; gy < g.h; ++gy) {
        const int y = baseline - g.top + gy;
        if (y < 0 || y >= img.height) continue;
        for (int gx = 0; gx < g.w; ++gx) {
          const int xx = x + g.left + gx;
          const unsigned a = g.a[gy * g.w + gx];
          if (xx < 0 || xx >= img.width || a == 0) continue;
          std::uint8_t* p = &img.rgba[4 * (std::size_t(y) * img.width + xx)];
          p[0] = static_cast<std::uint8_t>((col.r * a + p[0] * (255 - a)) / 255);
          p[1] = static_cast<std::uint8_t>((col.g * a + p[1] * (255 - a)) / 255);
          p[2] = static_cast<std::uint8_t>((col.b * a + p[2] * (255 - a)) / 255);
        }
      }
      x += g.advance;
    }
  }

  void shade_box(Image& img, int x0, int y0, int x1, int y1) const {
    x0 = std::max(0, x0), y0 = std::max(0, y0);
    x1 = std::min(img.width, x1), y1 = std::min(img.height, y1);
    for (int y = y0; y < y1; ++y) {
      for (int x = x0; x < x1; ++x) {
        std::uint8_t* p = &img.rgba[4 * (std::size_t(y) * img.width + x)];
        for (int k = 0; k < 3; ++k) p[k] = static_cast<std::uint8_t>(p[k] * 2 / 5);
      }
    }
  }

  void draw_caption(Image& img, double t_s, double min_sep_m) const {
    char buf[256];
    const char* ph = phase_name(now[0].phase);
    if (std::isfinite(min_sep_m)) {
      std::snprintf(buf, sizeof buf, "t = %.1f s    phase: %s    min separation: %.1f m", t_s, ph,
                    min_sep_m);
    } else {
      std::snprintf(buf, sizeof buf, "t = %.1f s    phase: %s", t_s, ph);
    }
    std::vector<std::pair<std::string, Rgb8>> lines = {{buf, Rgb8{255, 255, 255}}};
    if (!colliding.empty()) {
      std::string s = "collision:";
      for (std::size_t k = 0; k < colliding.size() && k < 4; ++k) {
        s += " " + run.uavs[colliding[k].first].id + "-" + run.uavs[colliding[k].second].id;
      }
      if (colliding.size() > 4) s += " ...";
      lines.emplace_back(s, Rgb8{255, 80, 70});
    }
    const int pad = std::max(3, line_h / 4);
    int w = 0;
    for (const auto& l : lines) w = std::max(w, text_width(l.first));
    shade_box(img, 0, 0, w + 2 * pad, int(lines.size()) * line_h + 2 * pad);
    for (std::size_t k = 0; k < lines.size(); ++k) {
      draw_text(img, pad, pad + ascent + int(k) * line_h, lines[k].first, lines[k].second);
    }
  }

  void render(double t_s, Image& out) {
    t_s = std::clamp(t_s, run.t_begin_s(), run.t_end_s());
    make_current();
    sample_at(run, t_s, now);
    double min_sep_m = 0;
    find_collisions(t_s, min_sep_m);
    setup_camera(t_s);

    glViewport(0, 0, W, H);
    glClearColor(kHorizon.r, kHorizon.g, kHorizon.b, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_CULL_FACE);
    glShadeModel(GL_SMOOTH);
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(proj.data());
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixd(view.data());

    // sky: a dome around the eye, behind everything
    glDisable(GL_LIGHTING);
    glDisable(GL_FOG);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    if (!ortho_cam) {
      glPushMatrix();
      glTranslated(eye_m.x(), eye_m.y(), eye_m.z());
      glScaled(sky_scale_m, sky_scale_m, sky_scale_m);
      glCallList(l_sky);
      glPopMatrix();
    }

    // lit world: light from high in the south-west, in world coordinates
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glEnable(GL_LIGHTING);
    glEnable(GL_LIGHT0);
    glEnable(GL_NORMALIZE);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT_AND_BACK, GL_AMBIENT_AND_DIFFUSE);
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE);
    const GLfloat zero4[4] = {0, 0, 0, 1};
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, zero4);
    const Vector3d ld = Vector3d(-0.35, -0.25, 0.9).normalized();
    const GLfloat lpos[4] = {float(ld.x()), float(ld.y()), float(ld.z()), 0};
    const GLfloat amb[4] = {0.45f, 0.45f, 0.45f, 1}, dif[4] = {0.62f, 0.62f, 0.62f, 1};
    glLightfv(GL_LIGHT0, GL_POSITION, lpos);
    glLightfv(GL_LIGHT0, GL_AMBIENT, amb);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, dif);
    glLightfv(GL_LIGHT0, GL_SPECULAR, zero4);
    if (!ortho_cam) {
      glEnable(GL_FOG);
      const GLfloat fc[4] = {kHorizon.r, kHorizon.g, kHorizon.b, 1};
      glFogi(GL_FOG_MODE, GL_LINEAR);
      glFogfv(GL_FOG_COLOR, fc);
      glFogf(GL_FOG_START, float(fog_start_m));
      glFogf(GL_FOG_END, float(fog_end_m));
    }
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1, 1);
    glCallList(l_ground);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glDisable(GL_LIGHTING);
    glLineWidth(1.0f);
    glCallList(l_grid);
    glEnable(GL_LIGHTING);
    glCallList(l_terrain);
    draw_obstacles();

    // trails and collision links: unlit, blended
    glDisable(GL_LIGHTING);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    draw_trails(t_s);
    glLineWidth(std::max(2.0f, H / 240.f));
    set_color(to_f(kCollisionRed));
    glBegin(GL_LINES);
    for (const auto& [i, j] : colliding) {
      glVertex3d(now[i].pos_m.x(), now[i].pos_m.y(), now[i].pos_m.z());
      glVertex3d(now[j].pos_m.x(), now[j].pos_m.y(), now[j].pos_m.z());
    }
    glEnd();

    // markers: screen-space, over the world but under the planes
    glDisable(GL_FOG);
    glDisable(GL_DEPTH_TEST);
    draw_markers();
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixd(proj.data());
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixd(view.data());

    // airplanes, lit, depth-tested against the terrain
    glEnable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glEnable(GL_LIGHTING);
    draw_planes();
    if (opts.spheres) {
      glEnable(GL_BLEND);
      draw_spheres();
    }
    glFinish();

    // flip to top-down rows; force opaque alpha (blending wrote into the alpha channel)
    out.width = W;
    out.height = H;
    out.rgba.resize(fb.size());
    const std::size_t row = std::size_t(W) * 4;
    for (int y = 0; y < H; ++y) {
      const std::uint8_t* src = &fb[std::size_t(H - 1 - y) * row];
      std::uint8_t* dst = &out.rgba[std::size_t(y) * row];
      std::copy(src, src + row, dst);
      for (std::size_t k = 3; k < row; k += 4) dst[k] = 255;
    }
    draw_caption(out, t_s, min_sep_m);
  }
};

FrameRenderer::FrameRenderer(const RunData& run, const RenderOptions& opts)
    : impl_(std::make_unique<Impl>(run, opts)) {
  validate_options(opts);
  if (run.tick_count() == 0 || run.uav_count() == 0)
    throw InputError(run.dir.string() + ": run has no ticks or no uavs");
  impl_->compute_bounds();
  impl_->compute_camera_keys();
  impl_->init_font();
  impl_->init_gl();
}

FrameRenderer::~FrameRenderer() = default;

void FrameRenderer::render(double t_s, Image& out) { impl_->render(t_s, out); }

std::optional<Eigen::Vector2d> FrameRenderer::project(const Eigen::Vector3d& p_m) const {
  return impl_->project(p_m);
}

const std::vector<std::pair<std::size_t, std::size_t>>& FrameRenderer::colliding_pairs() const {
  return impl_->colliding;
}

}  // namespace uavsim::render
