// PnpSolver: the metric pose of a camera from known 3-D points and their pixels, with the
// covariance that the pixel residuals imply.
//
// Both fiducial estimators end here, so a chessboard and an AprilTag layout give poses of the same
// quality measure. The solve has two stages:
//   1. Initialisation on undistorted normalised coordinates (CameraModel::Undistort), where the
//      camera is an ideal pinhole: IPPE (Collins and Bartoli 2014) for a planar target, which
//      returns both poses that a plane seen from afar cannot tell apart, or SQPnP (Terzakis and
//      Lourakis 2020) for a target that spans three dimensions.
//   2. Levenberg-Marquardt refinement of every candidate in DISTORTED pixel space through
//      CameraModel::Project, because that is where the corner detector's noise is independent and
//      isotropic: undistortion stretches it unevenly towards the image border, so a fit on
//      undistorted points would weight the border wrongly and its covariance would lie. The
//      candidate with the smaller residual wins.
// The covariance is sigma^2 (J^T J)^-1 at the optimum with sigma^2 = r^T r / (2N - 6) (see
// fiducial_pose.hpp for its layout). The Jacobian of Project with respect to the camera-frame
// point is taken by central differences, which keeps this code independent of the lens model;
// its truncation error (step 1e-6 of the point's distance) is below 1e-10 relative.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>

#include "radcal/camera/camera_model.hpp"
#include "radcal/fiducial/fiducial_pose.hpp"

namespace radcal::fiducial {

struct PnpOptions {
  /// Fewer usable correspondences give too_few_points. Four is the least that IPPE takes and
  /// leaves 2N - 6 = 2 degrees of freedom for sigma^2.
  std::size_t min_points = 4;
  /// A pose whose reprojection RMS exceeds this is residual_too_large [px].
  double max_reprojection_rms_px = 1.0;
  /// Levenberg-Marquardt iterations per candidate; the refinement from IPPE converges in 3-5.
  int max_iterations = 30;

  bool IsValid(std::string* error) const;
};

class PnpSolver {
 public:
  /// Asserts options.IsValid(nullptr) and camera.IsValid(nullptr).
  PnpSolver(const camera::CameraModel& camera, const PnpOptions& options);

  /// T_wc from points_w[i] (metres, in the target's world frame) seen at pixels_px[i] (distorted
  /// pixels). The spans must have equal sizes. A pixel that the camera model cannot undistort is
  /// left out; the rest must all lie in front of the camera at the solution.
  FiducialPose Solve(std::span<const Eigen::Vector3d> points_w,
                     std::span<const Eigen::Vector2d> pixels_px) const;

  const camera::CameraModel& camera() const { return camera_; }
  const PnpOptions& options() const { return options_; }

 private:
  camera::CameraModel camera_;
  PnpOptions options_;
};

}  // namespace radcal::fiducial
