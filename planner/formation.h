// planner/formation.h: formation geometry of the "lead plane - wingman" structure, eq. (7)-(9).
//
// Slots are given in the leader's body frame as (forward, right, up) metres. A wingman's target is
//   G_j = R(theta_0, psi_0) * slot_j + P_0                                    eq. (7)
// where R turns the leader's body axes into the inertial frame (x east, y north, z up).
//
// Where we depart from the printed paper: eq. (8) A_vf is the standard rotation about z, which
// treats body y as pointing LEFT, while section 3.2 says o_v y_v points right; and eq. (9) B_vf as
// printed, [[c 0 s][0 1 0][s 0 c]], is not a rotation (its determinant is cos^2 - sin^2, not 1).
// We implement the geometric intent: forward = heading (eq. 6), right = horizontal and to the
// right of the heading, up = completing the frame, i.e. R = A_vf(psi) * Ry(-theta) * diag(1,-1,1).
// tests/planner/formation_test.cpp pins this: distances are preserved at any leader attitude,
// and a slot 200 m right of a leader heading north lies 200 m east of it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "models/kinematics.h"

namespace uavsim {

// columns: the leader's forward, right and up unit vectors in the inertial frame
Eigen::Matrix3d body_to_world(double pitch_rad, double yaw_rad);

// eq. (7): world position of a slot of a leader in state `leader`
Eigen::Vector3d slot_to_world(const KinState& leader, const Eigen::Vector3d& slot_body_m);

// time derivative of eq. (7) for a leader flying with its state's speed and rates
Eigen::Vector3d slot_velocity(const KinState& leader, const Eigen::Vector3d& slot_body_m);

// Named formation shapes. Slot k (k = 0 .. n-1) belongs to the k-th wingman in scene order.
// shape: "v" (alias "wedge"), "line_abreast", "echelon_left", "echelon_right", "column",
// "diamond" (at most 3 wingmen). spacing_m: distance between neighbours along an arm;
// angle_deg: a V or echelon arm's angle from straight behind (default 45).
// Returns an empty string on success, else what is wrong (naming the shape rule).
std::string make_slots(const std::string& shape, int n_wingmen, double spacing_m, double angle_deg,
                       std::vector<Eigen::Vector3d>& out);

// the names make_slots accepts, for messages
const std::vector<std::string>& formation_shape_names();

// Smallest distance between any two members (slots and the leader at the origin).
double min_slot_separation(const std::vector<Eigen::Vector3d>& slots_body_m);

// Largest turn rate (rad/s, about the leader's up axis for yaw, its right axis for pitch) at
// which every slot's own speed stays within [speed_lo_mps, speed_hi_mps] for a leader at
// speed_mps, capped at rate_cap_rps. A slot at lateral offset r and forward offset f of a leader
// turning at omega moves at sqrt(omega^2 f^2 + (v + omega r)^2); both turn directions count.
double max_formation_turn_rate(const std::vector<Eigen::Vector3d>& slots_body_m, double speed_mps,
                               double speed_lo_mps, double speed_hi_mps, double rate_cap_rps,
                               bool pitch_axis);

}  // namespace uavsim
