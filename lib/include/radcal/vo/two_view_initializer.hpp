// Two-view initialisation of a monocular map: five-point essential matrix and its parallax check.
//
// Monocular odometry has no map to track against until two views with enough translation between
// them have been related. The essential matrix E = [t]x R of normalised correspondences is found
// with the five-point algorithm inside RANSAC (cv::findEssentialMat) and decomposed into the one of
// its four (R, t) that puts the points in front of both cameras (cv::recoverPose). That pose comes
// from RANSAC's best minimal sample (OpenCV does not polish it), so a two-view bundle adjustment
// over the inliers refines it (window_bundle_adjuster.hpp) before anything is triangulated. The
// translation is known only in direction: the initialisation sets |t| = 1, which fixes the scale of
// the whole segment that follows.
//
// RANSAC succeeds on a pure rotation too (any t fits), and then the triangulated depths are noise.
// The parallax check rejects that case: the inliers are triangulated with the recovered pose and
// the initialisation is accepted only if enough of them pass the triangulation gates and the median
// ray angle is large enough.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <vector>

#include "radcal/geometry/se3.hpp"

namespace radcal::vo {

struct TwoViewOptions {
  /// Focal length that converts the pixel thresholds to normalised units [px].
  double focal_px = 500.0;
  double essential_threshold_px = 1.0;
  double essential_confidence = 0.999;
  int min_points = 50;
  double min_median_parallax_rad = 0.035;
  /// Gates for each triangulated point.
  double min_point_parallax_rad = 0.0;
  double max_point_error_px = 2.0;
};

enum class TwoViewFailure { kNone, kTooFewCorrespondences, kEssentialFailed, kLowParallax };

struct TwoViewGeometry {
  /// Pose of the second camera from the first: p_1 = R p_0 + t, |t| = 1.
  geometry::SE3<double> T_10;
  /// One entry per input correspondence: the point in camera 0, or nullopt for an essential
  /// outlier or a point that failed a gate.
  std::vector<std::optional<Eigen::Vector3d>> p_0;
  std::size_t num_points = 0;
  double median_parallax_rad = 0.0;
};

/// x_0[i] and x_1[i] are the normalised coordinates of one feature in the two views.
/// std::nullopt on failure, with the reason in *failure if given.
std::optional<TwoViewGeometry> InitialiseTwoView(const std::vector<Eigen::Vector2d>& x_0,
                                                 const std::vector<Eigen::Vector2d>& x_1,
                                                 const TwoViewOptions& options,
                                                 TwoViewFailure* failure);

}  // namespace radcal::vo
