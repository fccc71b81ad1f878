// FiducialPose: the metric camera pose that one frame of a known target gives, and how sure it is.
//
// A fiducial (a chessboard, one AprilTag or a layout of several) defines the world frame w: its
// points are known in w, in metres, so the pose T_wc recovered from their images is metric (scale
// 1, docs/conventions.md) and p_w = R_wc p_c + t_wc.
//
// The covariance is that of the least-squares estimate, sigma^2 (J^T J)^-1, where J is the
// Jacobian of the 2N reprojection residuals [px] and sigma^2 = r^T r / (2N - 6) is the pixel noise
// estimated from the same residuals (thesis eq. 5.7 with the inverse that the print lacks). Its
// 6 x 6 layout is the perturbation
//   R_wc <- Exp(d_phi) R_wc,   t_wc <- t_wc + d_t,        order [d_phi_x, d_phi_y, d_phi_z,
//                                                                d_t_x, d_t_y, d_t_z],
// i.e. the rotation tangent under a LEFT perturbation (d_phi in w, radians) first, then the
// translation of the camera centre in w (metres). It is not the SE(3) twist of se3.hpp, whose
// translation part comes first and couples with the rotation. A consumer that perturbs on the
// right (R_wc Exp(d_b), body-frame error) uses R_wc^T P_phi R_wc for the rotation block.
//
// With only four correspondences (a single tag) 2N - 6 = 2, so sigma^2 itself is uncertain by a
// factor of two: weight such poses with care.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <string>

#include "radcal/fiducial/fiducial_status.hpp"
#include "radcal/geometry/se3.hpp"

namespace radcal::fiducial {

struct FiducialPose {
  FiducialStatus status = FiducialStatus::kNotFound;
  /// Why there is no pose, with the numbers that decided it; empty when ok.
  std::string message;

  /// Camera in the target's world frame (metres). Identity unless ok.
  geometry::SE3<double> T_wc;
  /// Covariance of [d_phi; d_t] as described above [rad^2, rad m, m^2]. Zero unless ok.
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  /// sqrt(r^T r / N) over the N correspondences, N the number of 2-D points [px]. Set whenever a
  /// pose was fitted (also for residual_too_large).
  double reprojection_rms_px = 0.0;
  /// Point correspondences used in the fit.
  std::size_t point_count = 0;

  bool ok() const { return status == FiducialStatus::kOk; }
};

}  // namespace radcal::fiducial
