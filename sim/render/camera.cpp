// sim/render/camera.cpp: camera framing and placement.
#include "sim/render/camera.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "sim/render/view_math.h"

namespace uavsim::render {
namespace {

using Eigen::Matrix4d;
using Eigen::Vector2d;
using Eigen::Vector3d;
using Eigen::Vector4d;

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

}  // namespace

std::optional<CameraKind> parse_camera(std::string_view name) {
  if (name == "overview") return CameraKind::kOverview;
  if (name == "chase") return CameraKind::kChase;
  if (name == "top") return CameraKind::kTop;
  if (name == "orbit") return CameraKind::kOrbit;
  return std::nullopt;
}

SceneBounds scene_bounds(const RunData& run) {
  SceneBounds b;
  b.lo_m = Vector3d::Constant(1e300);
  b.hi_m = Vector3d::Constant(-1e300);
  auto add = [&](const Vector3d& p) {
    b.lo_m = b.lo_m.cwiseMin(p);
    b.hi_m = b.hi_m.cwiseMax(p);
  };
  for (const TrajectorySample& s : run.samples) add(s.pos_m);
  for (const RunUav& u : run.uavs) {
    add(u.start_m);
    if (u.target_m) add(*u.target_m);
  }
  for (const Vector3d& w : run.waypoints_m) add(w);
  if (run.disperse_point_m) add(*run.disperse_point_m);
  b.ground_z_m = run.terrain.min_z_m();
  return b;
}

Camera::Camera(CameraKind kind, const RunData& run, const SceneBounds& bounds, int width,
               int height)
    : kind_(kind), run_(run), bounds_(bounds), W_(width), H_(height), fovy_rad_(55.0 * kPi / 180) {
  compute_keys();
}

void Camera::compute_keys() {
  const double t0 = run_.t_begin_s(), t1 = run_.t_end_s();
  const std::size_t nk = static_cast<std::size_t>(std::ceil((t1 - t0) / kKeyDt_s)) + 1;
  std::vector<std::vector<Vector3d>> pos(nk);
  std::vector<Vector3d> centroid(nk);
  std::vector<Vector2d> heading(nk);
  std::vector<TrajectorySample> s;
  for (std::size_t k = 0; k < nk; ++k) {
    sample_at(run_, std::min(t1, t0 + k * kKeyDt_s), s);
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
  key_center_m_ = gaussian_smooth(centroid, sigma);
  std::vector<double> need(nk);
  for (std::size_t k = 0; k < nk; ++k) {
    double r = 0;
    for (const Vector3d& p : pos[k]) r = std::max(r, (p - key_center_m_[k]).norm());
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
  key_radius_m_ = gaussian_smooth(slide, sigma);
  key_heading_ = gaussian_smooth(heading, 1.5 / kKeyDt_s);
}

template <class T>
T Camera::key_at(const std::vector<T>& keys, double t_s) const {
  const double u = std::clamp((t_s - run_.t_begin_s()) / kKeyDt_s, 0.0, double(keys.size() - 1));
  const std::size_t k = std::min(static_cast<std::size_t>(u), keys.size() - 1);
  if (k + 1 >= keys.size()) return keys.back();
  const double f = u - double(k);
  return keys[k] * (1 - f) + keys[k + 1] * f;
}

void Camera::update(double t_s, const std::vector<TrajectorySample>& now) {
  if (is_ortho()) {
    place_top();
  } else {
    place_perspective(t_s, now);
  }
}

// plan view, north up, framing the whole run once (like the paper's figures)
void Camera::place_top() {
  const double aspect = double(W_) / H_;
  const Vector3d& lo_m = bounds_.lo_m;
  const Vector3d& hi_m = bounds_.hi_m;
  const Vector3d mid = (lo_m + hi_m) / 2;
  double rmax = 0;
  for (const RunUav& u : run_.uavs) rmax = std::max(rmax, u.collision_radius_m);
  double hw = (hi_m.x() - lo_m.x()) / 2 * 1.08 + rmax + 20;
  double hh = (hi_m.y() - lo_m.y()) / 2 * 1.08 + rmax + 20;
  if (hw / hh > aspect)
    hh = hw / aspect;
  else
    hw = hh * aspect;
  const double top_z = std::max(hi_m.z(), bounds_.ground_z_m) + 1000;
  const double zmin = bounds_.ground_z_m - 10;
  eye_m_ = Vector3d(mid.x(), mid.y(), top_z);
  view_ = look_at(eye_m_, Vector3d(mid.x(), mid.y(), zmin), Vector3d(0, 1, 0));
  proj_ = ortho(-hw, hw, -hh, hh, 1.0, top_z - zmin + 1000);
  fog_start_m_ = fog_end_m_ = 0;
}

// chase: behind and above the lead; overview and orbit: the smoothed framing sphere, seen from
// the south-south-west (orbit: circling once per 60 s)
void Camera::place_perspective(double t_s, const std::vector<TrajectorySample>& now) {
  const double aspect = double(W_) / H_;
  const Vector3d z(0, 0, 1);
  const double half_min = std::min(fovy_rad_ / 2, std::atan(std::tan(fovy_rad_ / 2) * aspect));
  Vector3d center;
  double dist;
  if (kind_ == CameraKind::kChase) {
    const Vector3d lead = now[0].pos_m;
    Vector2d h = key_at(key_heading_, t_s);
    if (h.norm() < 1e-6) h = Vector2d(std::cos(now[0].yaw_rad), std::sin(now[0].yaw_rad));
    h.normalize();
    const Vector3d fwd(h.x(), h.y(), 0);
    eye_m_ = lead - 480.0 * fwd + 150.0 * z;
    center = lead + 150.0 * fwd;
    dist = 500;
  } else {
    center = key_at(key_center_m_, t_s);
    const double r = std::max(150.0, key_at(key_radius_m_, t_s) * 1.1 + 60);
    dist = r / std::sin(half_min);
    // elevation below half the vertical fov keeps the horizon in view
    const double el = 18.0 * kPi / 180;
    double az = -110.0 * kPi / 180;  // from the south-south-west
    if (kind_ == CameraKind::kOrbit) az += 2 * kPi * (t_s - run_.t_begin_s()) / 60.0;
    eye_m_ = center + dist * Vector3d(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                      std::sin(el));
    // keep the eye above the ground
    eye_m_.z() = std::max(eye_m_.z(), bounds_.ground_z_m + 20);
  }
  view_ = look_at(eye_m_, center, z);
  const double near_m = std::max(2.0, 0.01 * dist);
  sky_scale_m_ = 20 * near_m;
  proj_ = perspective(fovy_rad_, aspect, near_m, 600e3);
  fog_start_m_ = dist * 2 + 2000;
  fog_end_m_ = std::max(60e3, fog_start_m_ * 6);
}

double Camera::m_per_px(const Vector3d& p) const {
  if (is_ortho()) return 2.0 / (proj_(1, 1) * H_);
  const double depth = std::max(1.0, -(view_ * p.homogeneous()).z());
  return 2 * depth * std::tan(fovy_rad_ / 2) / H_;
}

std::optional<Vector2d> Camera::project(const Vector3d& p) const {
  const Vector4d c = proj_ * view_ * p.homogeneous();
  if (c.w() <= 0) return std::nullopt;
  const Vector3d ndc = c.head<3>() / c.w();
  if (ndc.z() < -1 || ndc.z() > 1) return std::nullopt;
  return Vector2d((ndc.x() + 1) / 2 * W_, (1 - ndc.y()) / 2 * H_);
}

}  // namespace uavsim::render
