// sim/render/camera.h: the four cameras (overview, chase, top, orbit), their smoothed framing
// keys, and the per-frame view and projection.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string_view>
#include <vector>

#include "sim/run_format.h"

namespace uavsim::render {

// RenderOptions::camera, parsed once (sim/render/README.md describes each)
enum class CameraKind { kOverview, kChase, kTop, kOrbit };

// "overview", "chase", "top" or "orbit"; nullopt for anything else
std::optional<CameraKind> parse_camera(std::string_view name);

// the box around everything a run draws (every sample, start, target, waypoint, the disperse
// point), and the lowest ground
struct SceneBounds {
  Eigen::Vector3d lo_m, hi_m;
  double ground_z_m = 0;
};
SceneBounds scene_bounds(const RunData& run);

// Built once per run: camera keys every kKeyDt_s (smoothed centre, containing radius, smoothed
// lead heading), then update() places the camera for each frame. Matrices are column-major, as
// glLoadMatrixd wants.
class Camera {
 public:
  Camera(CameraKind kind, const RunData& run, const SceneBounds& bounds, int width, int height);

  // view and projection at t_s, with `now` the UAVs sampled at t_s (the lead first)
  void update(double t_s, const std::vector<TrajectorySample>& now);

  CameraKind kind() const { return kind_; }
  bool is_ortho() const { return kind_ == CameraKind::kTop; }
  const Eigen::Matrix4d& view() const { return view_; }
  const Eigen::Matrix4d& proj() const { return proj_; }
  const Eigen::Vector3d& eye_m() const { return eye_m_; }
  double fog_start_m() const { return fog_start_m_; }
  double fog_end_m() const { return fog_end_m_; }
  double sky_scale_m() const { return sky_scale_m_; }  // sky dome radius: between near and far

  // metres per pixel at world point p (for constant-size airplane icons)
  double m_per_px(const Eigen::Vector3d& p) const;
  // pixel coordinates (x right, y down) of world point p; nullopt behind the camera or outside
  // the depth range
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p) const;

 private:
  static constexpr double kKeyDt_s = 0.5;
  void compute_keys();
  template <class T>
  T key_at(const std::vector<T>& keys, double t_s) const;
  void place_top();
  void place_perspective(double t_s, const std::vector<TrajectorySample>& now);

  CameraKind kind_;
  const RunData& run_;
  SceneBounds bounds_;
  int W_, H_;
  double fovy_rad_;

  // camera keys every kKeyDt_s from the first tick
  std::vector<Eigen::Vector3d> key_center_m_;
  std::vector<double> key_radius_m_;
  std::vector<Eigen::Vector2d> key_heading_;

  // per frame
  Eigen::Matrix4d view_ = Eigen::Matrix4d::Identity(), proj_ = Eigen::Matrix4d::Identity();
  Eigen::Vector3d eye_m_ = Eigen::Vector3d::Zero();
  double fog_start_m_ = 0, fog_end_m_ = 0;
  double sky_scale_m_ = 1000;
};

}  // namespace uavsim::render
