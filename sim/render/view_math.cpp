// sim/render/view_math.cpp: camera matrices and the airplane's attitude.
#include "sim/render/view_math.h"

#include <Eigen/Geometry>
#include <cmath>

namespace uavsim::render {

using Eigen::Matrix4d;
using Eigen::Vector3d;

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

}  // namespace uavsim::render
