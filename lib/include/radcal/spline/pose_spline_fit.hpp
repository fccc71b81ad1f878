// FitPoseSpline: least-squares fit of an SO(3) + R^3 B-spline trajectory to timed poses.
//
// The calibration starts from a trajectory that already follows the camera egomotion; this fit
// provides it. Knots are laid on a uniform grid with t0 at the first pose and enough segments that
// the last pose lies strictly inside the half-open domain. Each control point starts at the pose
// interpolated at the time where its basis function peaks, then Ceres minimises, per pose,
//   rotation:  Log(R_meas^T R_spline(t)) / rotation_sigma_rad    (body-frame error, 3 residuals)
//   position:  (p_spline(t) - p_meas) / position_sigma_m          (3 residuals)
// with quaternion control points on ceres::EigenQuaternionManifold. A segment that holds fewer than
// min_poses_per_segment poses leaves some control points weakly determined (or not at all, in a
// gap); for those segments a small prior pulls the body angular acceleration and the linear
// acceleration at mid-segment towards zero, weighted by the regularisation sigmas. Segments with
// enough poses are left unbiased.
//
// Errors come back as Result: invalid options, fewer than K poses, stamps that do not increase
// strictly, a time span shorter than one segment (dt), or a solver that ends without a usable
// solution.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "radcal/core/result.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/core/time.hpp"
#include "radcal/spline/so3_spline.hpp"
#include "radcal/spline/vector_spline.hpp"

namespace radcal::spline {

struct PoseSplineFitOptions {
  /// Knot spacing (thesis and iKalibr use 20-100 ms).
  Duration dt = std::chrono::milliseconds(50);
  /// Standard deviations that weight the pose residuals against each other and the prior.
  double rotation_sigma_rad = 1e-3;
  double position_sigma_m = 1e-3;
  /// Segments with fewer poses than this receive the acceleration prior (0 disables it).
  int min_poses_per_segment = 2;
  double angular_acceleration_sigma_radps2 = 10.0;
  double linear_acceleration_sigma_mps2 = 10.0;
  int max_iterations = 100;

  /// False with a message naming the first invalid field.
  bool IsValid(std::string* error) const;
};

struct PoseSplineFitSummary {
  std::size_t num_poses = 0;
  std::size_t num_knots = 0;
  std::size_t num_regularized_segments = 0;
  int num_iterations = 0;
  /// Residuals of the fitted spline at the poses: geodesic angle and Euclidean distance.
  double rms_rotation_rad = 0.0;
  double max_rotation_rad = 0.0;
  double rms_position_m = 0.0;
  double max_position_m = 0.0;
};

template <int K = 4>
struct PoseSplineFit {
  So3Spline<K> rotation;  // R_wb(t): the body's orientation in the world
  R3Spline<K> position;   // p_wb(t): the body's origin in the world
  PoseSplineFitSummary summary;
};

/// poses: T_world_body samples with strictly increasing stamps. Instantiated for K = 4 and 5.
template <int K = 4>
Result<PoseSplineFit<K>> FitPoseSpline(const std::vector<StampedPose>& poses,
                                       const PoseSplineFitOptions& options = {});

}  // namespace radcal::spline
