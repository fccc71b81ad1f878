// Two-view triangulation of a map point from normalised image coordinates.
//
// A point seen at normalised coordinates x_a in camera a and x_b in camera b (x = (X/Z, Y/Z) in the
// camera frame, already undistorted) lies where the two rays meet. The linear (DLT) solution is the
// null vector of the 4 x 4 system x P_3 - P_1, y P_3 - P_2 of both views, which for two views and
// small noise is as good as the optimal one; the bundle adjustment refines it afterwards. What
// makes a triangulated point trustworthy is not the solve but its gates: in front of both cameras,
// a ray angle (parallax) large enough that the depth is determined, and a small reprojection error
// in both views. Points that fail a gate are not created: a wrong map point costs more than a
// missing one.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "radcal/geometry/se3.hpp"

namespace radcal::vo {

struct TriangulationGate {
  /// Least angle between the two rays at the point [rad].
  double min_parallax_rad = 0.0;
  /// Largest reprojection error in either view, in normalised units (pixels / focal length).
  double max_error_normalised = 0.0;
};

struct TriangulatedPoint {
  Eigen::Vector3d p_w = Eigen::Vector3d::Zero();
  double parallax_rad = 0.0;
};

/// Triangulates from camera poses T_aw, T_bw (world -> camera) and normalised observations.
/// std::nullopt if the point fails a gate or the rays are (numerically) parallel.
std::optional<TriangulatedPoint> TriangulatePoint(const geometry::SE3<double>& T_aw,
                                                  const Eigen::Vector2d& x_a,
                                                  const geometry::SE3<double>& T_bw,
                                                  const Eigen::Vector2d& x_b,
                                                  const TriangulationGate& gate);

/// Normalised reprojection of p_w into camera T_cw; std::nullopt behind the camera.
std::optional<Eigen::Vector2d> ProjectNormalised(const geometry::SE3<double>& T_cw,
                                                 const Eigen::Vector3d& p_w);

}  // namespace radcal::vo
