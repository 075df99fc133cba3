// sim/render/frame_renderer.cpp: one frame of a run, as a fixed sequence of passes: sky, terrain,
// obstacles, trails, markers, airplanes, collision spheres, then the caption composited on the
// CPU. The pieces live beside it: gl_context (OSMesa), meshes and terrain (display lists),
// camera (framing and matrices), caption (FreeType), view_math and colours.
#include "sim/render/frame_renderer.h"

#include <GL/gl.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "sim/palette.h"
#include "sim/render/camera.h"
#include "sim/render/caption.h"
#include "sim/render/colours.h"
#include "sim/render/gl_context.h"
#include "sim/render/meshes.h"
#include "sim/render/terrain.h"
#include "sim/render/view_math.h"

namespace uavsim::render {
namespace {

using Eigen::Matrix4d;
using Eigen::Vector3d;

// the display lists of one renderer, in one block of names from GlContext::alloc_lists
struct Lists {
  static constexpr GLsizei kCount = 8;
  GLuint plane, sphere, cyl, box, terrain, ground, sky, grid;
  explicit Lists(GLuint base)
      : plane(base),
        sphere(base + 1),
        cyl(base + 2),
        box(base + 3),
        terrain(base + 4),
        ground(base + 5),
        sky(base + 6),
        grid(base + 7) {}
};

void set_color(Rgbf c, float a = 1) { glColor4f(c.r, c.g, c.b, a); }

void load_matrices(const Camera& cam) {
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(cam.proj().data());
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(cam.view().data());
}

// 2-d shapes at projected points, in window pixels (y up for GL)
enum class Shape { kCircle, kSquare, kTriangle, kDiamond, kPlus };

}  // namespace

struct FrameRenderer::Impl {
  const RunData& run;
  RenderOptions opts;
  int W, H;
  // in the order the constructor used to run: framing and font (user errors) before GL
  SceneBounds bounds;
  Camera cam;
  Font font;
  GlContext gl;
  Lists lists;

  // per-frame state
  std::vector<TrajectorySample> now;
  std::vector<std::pair<std::size_t, std::size_t>> colliding;
  std::vector<bool> in_collision;

  Impl(const RunData& r, const RenderOptions& o, CameraKind kind)
      : run(r),
        opts(o),
        W(o.width),
        H(o.height),
        bounds(scene_bounds(r)),
        cam(kind, r, bounds, W, H),
        font(o.font_path, std::clamp(H / 32, 11, 64)),
        gl(W, H),
        lists(gl.alloc_lists(Lists::kCount)) {
    compile_lists();
  }

  void compile_lists() {
    compile_list(lists.plane, airplane_mesh());
    compile_list(lists.sphere, sphere_mesh());
    compile_list(lists.cyl, cylinder_mesh());
    compile_list(lists.box, box_mesh());
    build_terrain(
        run.terrain, bounds.lo_m, bounds.hi_m,
        TerrainLists{.ground = lists.ground, .grid = lists.grid, .heightfield = lists.terrain});
    build_sky(lists.sky);
  }

  Rgbf uav_rgb(std::size_t i) const {
    return in_collision[i] ? to_f(kCollisionRed) : to_f(run.uavs[i].rgb);
  }

  // ---- per frame, in the order render() calls them ----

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

  void begin_frame() {
    glViewport(0, 0, W, H);
    glClearColor(kHorizon.r, kHorizon.g, kHorizon.b, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glDisable(GL_CULL_FACE);
    glShadeModel(GL_SMOOTH);
    load_matrices(cam);
  }

  // sky: a dome around the eye, behind everything
  void draw_sky() {
    glDisable(GL_LIGHTING);
    glDisable(GL_FOG);
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    if (cam.is_ortho()) return;
    glPushMatrix();
    const Vector3d& eye = cam.eye_m();
    glTranslated(eye.x(), eye.y(), eye.z());
    const double s = cam.sky_scale_m();
    glScaled(s, s, s);
    glCallList(lists.sky);
    glPopMatrix();
  }

  // lit world: light from high in the south-west, in world coordinates; distance fog in
  // perspective views
  void setup_light_and_fog() {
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
    if (!cam.is_ortho()) {
      glEnable(GL_FOG);
      const GLfloat fc[4] = {kHorizon.r, kHorizon.g, kHorizon.b, 1};
      glFogi(GL_FOG_MODE, GL_LINEAR);
      glFogfv(GL_FOG_COLOR, fc);
      glFogf(GL_FOG_START, float(cam.fog_start_m()));
      glFogf(GL_FOG_END, float(cam.fog_end_m()));
    }
  }

  // ground (pushed back so the grid lies on it), the unlit grid, the lit heightfield
  void draw_terrain() {
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1, 1);
    glCallList(lists.ground);
    glDisable(GL_POLYGON_OFFSET_FILL);
    glDisable(GL_LIGHTING);
    glLineWidth(1.0f);
    glCallList(lists.grid);
    glEnable(GL_LIGHTING);
    glCallList(lists.terrain);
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
          glCallList(lists.sphere);
          break;
        case Obstacle::Type::kBox:
          glScaled(o.half_extents_m.x(), o.half_extents_m.y(), o.half_extents_m.z());
          glCallList(lists.box);
          break;
        case Obstacle::Type::kCylinder:
          glScaled(o.radius_m, o.radius_m, std::max(1e-3, o.z_max_m - o.z_min_m));
          glCallList(lists.cyl);
          break;
      }
      glPopMatrix();
    }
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

  // a red line between the two UAVs of each colliding pair
  void draw_collision_links() {
    glLineWidth(std::max(2.0f, H / 240.f));
    set_color(to_f(kCollisionRed));
    glBegin(GL_LINES);
    for (const auto& [i, j] : colliding) {
      glVertex3d(now[i].pos_m.x(), now[i].pos_m.y(), now[i].pos_m.z());
      glVertex3d(now[j].pos_m.x(), now[j].pos_m.y(), now[j].pos_m.z());
    }
    glEnd();
  }

  void marker(const Vector3d& p, Shape s, Rgbf c, double size_px) {
    const auto q = cam.project(p);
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

  // waypoints, disperse point, starts, targets and wingmen's slots, in window pixels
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
    const double span_px = std::max(14.0, cam.kind() == CameraKind::kChase ? H / 8.0 : H / 17.0);
    for (std::size_t i = 0; i < run.uav_count(); ++i) {
      const TrajectorySample& u = now[i];
      const double scale = std::max(12.0, span_px * cam.m_per_px(u.pos_m));
      // the mesh is in the renderer's (forward, left, up) body frame; attitude() maps it to world
      const Eigen::Matrix3d r = attitude(u.pitch_rad, u.yaw_rad);
      Matrix4d m = Matrix4d::Identity();
      m.topLeftCorner<3, 3>() = r * scale;
      m.topRightCorner<3, 1>() = u.pos_m;
      glPushMatrix();
      glMultMatrixd(m.data());
      set_color(uav_rgb(i));
      glCallList(lists.plane);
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
      glCallList(lists.sphere);
      glPopMatrix();
    }
    glDepthMask(GL_TRUE);
  }

  // the time, the lead's phase, the smallest separation, and the colliding pairs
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
        s.append(" ").append(run.uavs[colliding[k].first].id).append("-");
        s.append(run.uavs[colliding[k].second].id);
      }
      if (colliding.size() > 4) s += " ...";
      lines.emplace_back(s, Rgb8{255, 80, 70});
    }
    draw_caption_box(img, font, lines);
  }

  void render(double t_s, Image& out) {
    // the state at t_s
    t_s = std::clamp(t_s, run.t_begin_s(), run.t_end_s());
    gl.make_current();
    sample_at(run, t_s, now);
    double min_sep_m = 0;
    find_collisions(t_s, min_sep_m);
    cam.update(t_s, now);

    // the world, back to front
    begin_frame();
    draw_sky();
    setup_light_and_fog();
    draw_terrain();
    draw_obstacles();

    // trails and collision links: unlit, blended
    glDisable(GL_LIGHTING);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    draw_trails(t_s);
    draw_collision_links();

    // markers: screen-space, over the world but under the planes
    glDisable(GL_FOG);
    glDisable(GL_DEPTH_TEST);
    draw_markers();
    load_matrices(cam);

    // airplanes, lit, depth-tested against the terrain; then the translucent spheres
    glEnable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glEnable(GL_LIGHTING);
    draw_planes();
    if (opts.spheres) {
      glEnable(GL_BLEND);
      draw_spheres();
    }

    // read back, then the caption on the CPU
    gl.read_image(out);
    draw_caption(out, t_s, min_sep_m);
  }
};

namespace {

// the options, checked, and the run, which must have ticks and UAVs; throws InputError
CameraKind checked_camera(const RunData& run, const RenderOptions& opts) {
  validate_options(opts);
  if (run.tick_count() == 0 || run.uav_count() == 0)
    throw InputError(run.dir.string() + ": run has no ticks or no uavs");
  return *parse_camera(opts.camera);
}

}  // namespace

FrameRenderer::FrameRenderer(const RunData& run, const RenderOptions& opts)
    : impl_(std::make_unique<Impl>(run, opts, checked_camera(run, opts))) {}

FrameRenderer::~FrameRenderer() = default;

void FrameRenderer::render(double t_s, Image& out) { impl_->render(t_s, out); }

std::optional<Eigen::Vector2d> FrameRenderer::project(const Eigen::Vector3d& p_m) const {
  return impl_->cam.project(p_m);
}

const std::vector<std::pair<std::size_t, std::size_t>>& FrameRenderer::colliding_pairs() const {
  return impl_->colliding;
}

}  // namespace uavsim::render
