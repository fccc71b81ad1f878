// Camera pose from 3D map points and their 2D observations (perspective-n-point).
//
// Between keyframes the odometry tracks the camera against the map: each live feature track with a
// triangulated point gives one 3D-2D correspondence. A minimal solver (AP3P, four points) inside
// RANSAC rejects the tracks that drifted onto another surface, then Levenberg-Marquardt
// (cv::solvePnPRefineLM) minimises the reprojection error over the inliers, and the inliers are
// re-selected with the refined pose. Observations are normalised coordinates; they are scaled by
// one focal length so that the RANSAC threshold and the reported RMS are in pixels.
//
// Why not fiducial::PnpSolver: a target's corners are known to belong to it, so that solver fits
// every correspondence, in distorted pixels, and reports a covariance; the odometry's
// correspondences include tracks that slid onto another surface, so this one must find the
// inliers first (RANSAC) and has no use for a covariance of a pose the window bundle adjustment
// refines anyway.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "radcal/geometry/se3.hpp"

namespace radcal::vo {

struct PnpOptions {
  double focal_px = 500.0;
  double threshold_px = 2.0;
  int ransac_iterations = 100;
  double confidence = 0.99;
};

struct PnpPose {
  /// World -> camera.
  geometry::SE3<double> T_cw;
  /// Indices of the inlier correspondences, ascending.
  std::vector<int> inliers;
  /// Reprojection RMS over the inliers [px].
  double rms_px = 0.0;
};

/// std::nullopt with fewer than 4 correspondences or when RANSAC finds no pose.
std::optional<PnpPose> EstimatePosePnp(const std::vector<Eigen::Vector3d>& p_w,
                                       const std::vector<Eigen::Vector2d>& x_c,
                                       const PnpOptions& options);

}  // namespace radcal::vo
