// CameraModel: the intrinsics of a pinhole camera with lens distortion, and the maps between
// camera-frame points, distorted pixels, normalised image coordinates and bearings.
//
// A point p_c = (X, Y, Z) in the camera frame (OpenCV: x right, y down, z forward, Z > 0) is seen
// at the normalised coordinates x = (X / Z, Y / Z); the lens moves it to distorted normalised
// coordinates x_d = D(x), and the pixel is u = fx x_d + cx, v = fy y_d + cy (no skew; pixel centres
// at integer coordinates, OpenCV's convention). D is one of
//   kNone              x_d = x;
//   kRadialTangential  OpenCV's and Kalibr's "radtan" (plumb bob), coefficients k1 k2 p1 p2 [k3]:
//                        r^2 = x^2 + y^2, g = 1 + k1 r^2 + k2 r^4 + k3 r^6,
//                        x_d = g x + 2 p1 x y + p2 (r^2 + 2 x^2),
//                        y_d = g y + p1 (r^2 + 2 y^2) + 2 p2 x y;
//   kEquidistant       cv::fisheye's and Kalibr's "equidistant", coefficients k1 k2 k3 k4:
//                        r = |x|, theta = atan(r),
//                        theta_d = theta (1 + k1 theta^2 + k2 theta^4 + k3 theta^6 + k4 theta^8),
//                        x_d = (theta_d / r) x.
// Feature trackers work on distorted pixels and the geometry on normalised coordinates, so the hot
// path is the inverse map for a few hundred points per frame, never a remap of the whole image.
// The inverse has no closed form: Undistort solves it by Newton's method (a 2x2 system for radtan,
// a scalar one in theta for equidistant), which converges quadratically from x = x_d for any
// lens that a calibration tool would accept, and reports failure instead of returning a point
// where the distortion map folds over (its Jacobian is no longer positive definite in the
// orientation sense), since a fold means the pixel has two preimages and neither is trustworthy.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

namespace radcal::camera {

enum class DistortionModel { kNone, kRadialTangential, kEquidistant };

/// "none", "radtan", "equidistant" (Kalibr's names).
const char* ToString(DistortionModel model);

struct CameraModel {
  int width_px = 0;
  int height_px = 0;
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  DistortionModel distortion = DistortionModel::kNone;
  /// kRadialTangential: k1 k2 p1 p2 [k3] (OpenCV order); kEquidistant: k1 k2 k3 k4 (cv::fisheye /
  /// Kalibr); kNone: empty.
  std::vector<double> distortion_coefficients;

  /// Positive size and focal lengths, finite numbers, and the coefficient count of the model.
  bool IsValid(std::string* error) const;

  /// K = [fx 0 cx; 0 fy cy; 0 0 1].
  cv::Matx33d CameraMatrix() const;

  /// Camera-frame point -> distorted pixel; std::nullopt unless Z > 0. The pixel may lie outside
  /// the image: the caller decides what is in view.
  std::optional<Eigen::Vector2d> Project(const Eigen::Vector3d& p_c) const;

  /// Distorted pixel -> undistorted normalised image coordinates (X/Z, Y/Z). std::nullopt if the
  /// Newton iteration does not converge, lands on a fold of the distortion map, or (equidistant)
  /// the ray is at or beyond 90 degrees from the optical axis.
  std::optional<Eigen::Vector2d> Undistort(const Eigen::Vector2d& pixel) const;

  /// Undistort for a feature track. `normalised` is resized to pixels.size(); a point whose
  /// inverse fails is set to NaN (both coordinates) so that indices stay aligned with the input.
  void UndistortPoints(const std::vector<cv::Point2f>& pixels,
                       std::vector<cv::Point2f>* normalised) const;

  /// Unit bearing (ray direction in the camera frame, Z > 0) of a distorted pixel.
  std::optional<Eigen::Vector3d> Bearing(const Eigen::Vector2d& pixel) const;

  /// Distorted normalised coordinates of undistorted ones, x_d = D(x) (exposed for tests and for
  /// code that works in normalised units).
  Eigen::Vector2d Distort(const Eigen::Vector2d& x) const;

  /// Same size, intrinsics, model and coefficients (exact comparison).
  bool operator==(const CameraModel&) const = default;
};

}  // namespace radcal::camera
