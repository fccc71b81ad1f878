#include "radcal/calib/camera_velocity.hpp"

#include <utility>

namespace radcal::calib {

Result<CameraVelocity> CameraVelocity::Fit(const std::vector<StampedPose>& T_wc,
                                           const spline::PoseSplineFitOptions& options) {
  Result<spline::PoseSplineFit<4>> fit = spline::FitPoseSpline<4>(T_wc, options);
  if (!fit.ok()) return fit.error();
  return CameraVelocity(std::move(fit).value());
}

CameraVelocity::CameraVelocity(spline::PoseSplineFit<4> fit) : fit_(std::move(fit)) {}

std::optional<CameraVelocitySample> CameraVelocity::Evaluate(Timestamp t_camera_clock) const {
  // Rotation and position splines share one grid (FitPoseSpline), so one domain test covers both.
  if (!Contains(t_camera_clock)) return std::nullopt;
  const spline::So3Kinematics<double> kin = fit_.rotation.Kinematics<2>(t_camera_clock, true);
  const Eigen::Vector3d dp_w = fit_.position.FirstDerivative(t_camera_clock);
  const Eigen::Vector3d ddp_w = fit_.position.SecondDerivative(t_camera_clock);
  CameraVelocitySample sample;
  sample.v_c = kin.R_wb.transpose() * dp_w;
  sample.omega_c_radps = kin.omega_b;
  // d/dt (R^T dp) = (R Hat(omega))^T dp + R^T ddp = -omega x v_c + R^T ddp.
  sample.dv_c_dt = -kin.omega_b.cross(sample.v_c) + kin.R_wb.transpose() * ddp_w;
  sample.alpha_c_radps2 = kin.alpha_b;
  return sample;
}

}  // namespace radcal::calib
