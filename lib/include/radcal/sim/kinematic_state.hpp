// KinematicState: pose, velocity and acceleration of one frame at one instant, exact to round-off.
//
// The simulator's ground truth is analytic: every trajectory is a closed-form function of time
// whose first and second derivatives are closed forms too, so the true radar velocity that the
// Doppler of a static scatterer encodes is known exactly, not through finite differences. The state
// of a frame x moving in the scene frame s (the static, gravity-aligned frame where scatterers
// live) is
//   T_sx                pose, p_s = R_sx p_x + t_sx,
//   v_s, a_s            velocity and acceleration of the origin of x w.r.t. s, expressed in s,
//   omega_x, alpha_x    angular velocity and acceleration of x w.r.t. s, expressed in x
//                       (the body rates: dR_sx/dt = R_sx Hat(omega_x)).
//
// A sensor bolted to the body b at T_bx moves with the rigid-body relations
//   v_s(x) = v_s(b) + R_sb (omega_b x t_bx),
//   a_s(x) = a_s(b) + R_sb (alpha_b x t_bx + omega_b x (omega_b x t_bx)),
//   omega_x = R_bx^T omega_b,   alpha_x = R_bx^T alpha_b,
// which is what AttachedFrameState computes. The radar ego-velocity of docs/conventions.md is
// VelocityInBody() of the radar's state.
#pragma once

#include <Eigen/Core>

#include "radcal/geometry/se3.hpp"

namespace radcal::sim {

struct KinematicState {
  geometry::SE3<double> T_sx;
  Eigen::Vector3d v_s_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d a_s_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d omega_x_radps = Eigen::Vector3d::Zero();
  Eigen::Vector3d alpha_x_radps2 = Eigen::Vector3d::Zero();

  /// Velocity of the frame w.r.t. the scene, expressed in the frame itself [m/s].
  Eigen::Vector3d VelocityInBody() const { return T_sx.R.transpose() * v_s_mps; }
};

/// State of a frame x rigidly attached to the body whose state is `body`, at T_bx (p_b = T_bx p_x).
KinematicState AttachedFrameState(const KinematicState& body, const geometry::SE3<double>& T_bx);

}  // namespace radcal::sim
