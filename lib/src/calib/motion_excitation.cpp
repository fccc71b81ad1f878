#include "radcal/calib/motion_excitation.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <vector>

namespace radcal::calib {

MotionExcitation MeasureMotionExcitation(const CameraVelocity& camera,
                                         const MotionExcitationOptions& options) {
  std::vector<CameraVelocitySample> samples;
  for (Timestamp t = camera.begin(); camera.Contains(t); t += options.sample_spacing) {
    if (const std::optional<CameraVelocitySample> sample = camera.Evaluate(t)) {
      samples.push_back(*sample);
    }
  }
  MotionExcitation excitation;
  if (samples.empty()) {
    excitation.description = "no camera motion to judge";
    return excitation;
  }
  Eigen::Matrix3d rates = Eigen::Matrix3d::Zero();
  double speed_sq_sum = 0.0;
  for (const CameraVelocitySample& s : samples) {
    rates += s.omega_c_radps * s.omega_c_radps.transpose();
    speed_sq_sum += s.v_c.squaredNorm();
  }
  rates /= static_cast<double>(samples.size());
  // Eigen sorts the eigenvalues of a self-adjoint matrix in increasing order.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> rate_axes(rates);
  excitation.axis_rates_radps = rate_axes.eigenvalues().cwiseMax(0.0).reverse().cwiseSqrt();
  excitation.principal_rotation_axis = rate_axes.eigenvectors().col(2).normalized();

  const double min_speed =
      options.min_relative_speed * std::sqrt(speed_sq_sum / static_cast<double>(samples.size()));
  Eigen::Matrix3d directions = Eigen::Matrix3d::Zero();
  int moving = 0;
  for (const CameraVelocitySample& s : samples) {
    const double speed = s.v_c.norm();
    if (!(speed > min_speed)) continue;
    const Eigen::Vector3d unit = s.v_c / speed;
    directions += unit * unit.transpose();
    ++moving;
  }
  if (moving > 0) {
    directions /= static_cast<double>(moving);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> spread(directions);
    excitation.direction_spread = spread.eigenvalues().reverse();
    excitation.principal_travel_direction = spread.eigenvectors().col(2).normalized();
  }
  excitation.rotates_about_two_axes =
      excitation.axis_rates_radps[1] >= options.min_second_axis_rate_radps;
  excitation.direction_varies = excitation.direction_spread[1] >= options.min_direction_spread;
  if (!excitation.rotates_about_two_axes) {
    excitation.description =
        "the camera turns about one axis only, so the lever arm along it is unseen: tilt or roll "
        "the rig as well";
  }
  if (!excitation.direction_varies) {
    if (!excitation.description.empty()) excitation.description += "; ";
    excitation.description +=
        "the camera travels in one direction only, so the rotation about it is unseen: move "
        "sideways or up and down as well";
  }
  return excitation;
}

}  // namespace radcal::calib
