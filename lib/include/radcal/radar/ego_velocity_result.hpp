// EgoVelocityResult: what one radar frame says about the radar's velocity, and how sure it is.
//
// The velocity v_r_mps is the radar's velocity w.r.t. the world, expressed in r
// (docs/conventions.md); the covariance is the one a calibration weights its residual with (thesis
// eq. 5.31). Both are meaningful only when HasEstimate(status) (ok or zero); otherwise v_r_mps is
// zero and the covariance is zero, and the status says why.
//
// In planar mode (planar == true) the z row and column of the covariance are zero and vz = 0: vz
// is not estimated, not known to be zero. A consumer uses the top-left 2x2 block and must not
// invert the 3x3 matrix.
//
// The inlier mask is parallel to the frame's points (1 = used in the final fit, 0 = gated out or
// an outlier). The result owns its buffers: a caller that passes the same result object to every
// EgoVelocityEstimator::Estimate call keeps the steady state free of allocations.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "radcal/radar/ego_velocity_status.hpp"

namespace radcal::radar {

struct EgoVelocityResult {
  EgoVelocityStatus status = EgoVelocityStatus::kTooFewPoints;
  /// Radar velocity w.r.t. the world, in r [m/s].
  Eigen::Vector3d v_r_mps = Eigen::Vector3d::Zero();
  /// Covariance of v_r_mps [m^2/s^2].
  Eigen::Matrix3d covariance_v_r = Eigen::Matrix3d::Zero();
  /// True when only vx, vy were estimated (see above).
  bool planar = false;

  /// Points in the frame, points that passed the gates, points in the final fit.
  std::size_t point_count = 0;
  std::size_t gated_count = 0;
  std::size_t inlier_count = 0;
  /// Parallel to the frame's points: 1 for an inlier of the final fit.
  std::vector<std::uint8_t> inlier_mask;
  /// RANSAC samples drawn (0 for a standstill or a frame rejected before RANSAC).
  int iterations = 0;

  /// Root mean square Doppler residual of the final fit, sqrt(e^T e / (N - d)) [m/s]; for a
  /// standstill the spread of the inliers' Dopplers around 0.
  double residual_sigma_mps = 0.0;
  /// Smallest singular value of A / sqrt(N) over the final fit's directions (see
  /// EgoVelocityOptions::min_direction_spread); 0 when no fit was attempted.
  double direction_spread = 0.0;
  /// Inliers whose Doppler was unwrapped by a non-zero fold (only with doppler_ambiguity_mps).
  std::size_t unwrapped_count = 0;
  /// True when the previous frame's estimate chose the folds of the RANSAC samples.
  bool used_prior = false;

  /// inlier_count / gated_count, 0 for an empty gate.
  double InlierRatio() const {
    return gated_count == 0 ? 0.0
                            : static_cast<double>(inlier_count) / static_cast<double>(gated_count);
  }
};

}  // namespace radcal::radar
