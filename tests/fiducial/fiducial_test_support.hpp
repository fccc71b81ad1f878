// Shared pieces of the fiducial tests: test lenses, board geometry, random views of a board, and
// the error measures (pose error, NEES) in the covariance's own convention.
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "radcal/camera/camera_model.hpp"
#include "radcal/fiducial/fiducial_pose.hpp"
#include "radcal/geometry/se3.hpp"
#include "radcal/geometry/so3.hpp"
#include "radcal/sim/random.hpp"

namespace radcal::fiducial::test {

/// A 640 x 480 camera with f = 500 px and, by model, a typical lens: radtan as an OpenCV
/// calibration of a 90 degree webcam gives, equidistant as Kalibr gives for a mild fisheye.
inline camera::CameraModel TestCamera(camera::DistortionModel model) {
  camera::CameraModel camera;
  camera.width_px = 640;
  camera.height_px = 480;
  camera.fx_px = 500.0;
  camera.fy_px = 502.0;
  camera.cx_px = 321.3;
  camera.cy_px = 238.7;
  camera.distortion = model;
  if (model == camera::DistortionModel::kRadialTangential) {
    camera.distortion_coefficients = {-0.12, 0.05, 4e-4, -3e-4, 0.0};
  } else if (model == camera::DistortionModel::kEquidistant) {
    camera.distortion_coefficients = {0.02, -0.01, 0.004, -0.001};
  }
  return camera;
}

/// (i s, j s, 0), i fastest: sim::CheckerboardCorners' layout.
inline std::vector<Eigen::Vector3d> BoardPoints(int nx, int ny, double square_m) {
  std::vector<Eigen::Vector3d> points;
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) points.emplace_back(i * square_m, j * square_m, 0.0);
  }
  return points;
}

/// A camera 1.2-2.5 m in front of the board's centre, tilted up to ~30 degrees off the board
/// normal, rolled by any angle, aimed within a few centimetres of the centre.
inline geometry::SE3<double> LookAtBoard(int nx, int ny, double square_m, sim::Random& rng) {
  const Eigen::Vector3d centre_w(0.5 * (nx - 1) * square_m, 0.5 * (ny - 1) * square_m, 0.0);
  const Eigen::Vector3d tilt(rng.Uniform(-0.5, 0.5), rng.Uniform(-0.5, 0.5), 0.0);
  const double roll = rng.Uniform(-std::numbers::pi, std::numbers::pi);
  geometry::SE3<double> T_wc;
  T_wc.R = geometry::ExpSO3<double>(tilt) * geometry::ExpSO3<double>(Eigen::Vector3d(0, 0, roll));
  const Eigen::Vector3d aim_w =
      centre_w + Eigen::Vector3d(rng.Uniform(-0.05, 0.05), rng.Uniform(-0.05, 0.05), 0.0);
  T_wc.t = aim_w - T_wc.R * Eigen::Vector3d(0.0, 0.0, rng.Uniform(1.2, 2.5));
  return T_wc;
}

struct PoseErrorValues {
  Eigen::Vector3d phi_w;  // Log(R_est R_true^T), the left error
  Eigen::Vector3d t_w;    // t_est - t_true
  double rotation_rad = 0.0;
  double translation_m = 0.0;
};

inline PoseErrorValues PoseError(const geometry::SE3<double>& T_est,
                                 const geometry::SE3<double>& T_true) {
  PoseErrorValues e;
  e.phi_w = geometry::LogSO3<double>(T_est.R * T_true.R.transpose());
  e.t_w = T_est.t - T_true.t;
  e.rotation_rad = e.phi_w.norm();
  e.translation_m = e.t_w.norm();
  return e;
}

/// e^T P^-1 e with e = [phi_w; t_w] (the covariance's layout, fiducial_pose.hpp).
inline double Nees(const FiducialPose& pose, const geometry::SE3<double>& T_true) {
  const PoseErrorValues e = PoseError(pose.T_wc, T_true);
  Eigen::Matrix<double, 6, 1> v;
  v << e.phi_w, e.t_w;
  return v.dot(pose.covariance.ldlt().solve(v));
}

}  // namespace radcal::fiducial::test
