// sim/render/view_math.h: the small matrix helpers of the renderer: camera matrices (column-major
// Eigen, as glLoadMatrixd wants) and the airplane's attitude.
#pragma once

#include <Eigen/Core>
#include <numbers>

namespace uavsim::render {

inline constexpr double kPi = std::numbers::pi;

// view matrix of an eye at `eye` looking at `center` with `up` roughly up (gluLookAt)
Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& center,
                        const Eigen::Vector3d& up);

// perspective projection, vertical field of view fovy_rad, near n and far f > n > 0
// (gluPerspective)
Eigen::Matrix4d perspective(double fovy_rad, double aspect, double n, double f);

// orthographic projection of the box l..r x b..t x n..f (glOrtho)
Eigen::Matrix4d ortho(double l, double r, double b, double t, double n, double f);

// The renderer's body frame is (x forward, y LEFT, z up), not the (forward, right, up) of
// planner/formation.h: a right-handed frame keeps the airplane mesh's triangle winding, which
// two-sided lighting uses to pick each face's normal, so frames do not change. The conversion is
// here and only here: attitude() = body_to_world() of planner/formation.h times diag(1, -1, 1).
// Nothing in a body frame reaches the renderer from a run: trajectory.csv carries world
// positions (x east, y north, z up) and pitch and yaw, from which this builds its own axes.
//
// columns: the forward, left and up unit vectors in the world frame
Eigen::Matrix3d attitude(double pitch_rad, double yaw_rad);

}  // namespace uavsim::render
