// MotionExcitation: whether the camera's motion in a window can show the radar-camera extrinsic,
// judged from the motion itself rather than from the information of a fit.
//
// The information of a fit counts noise as excitation: the spline through noisy poses wobbles
// about every axis, and a lever arm along the yaw axis of a car that only yaws on a plane then
// looks determined to a few centimetres (tests/calib). Two properties of the motion decide what
// the radar-camera constraint s v_c = R_cr v_r - omega_c x t_cr can tell, and neither can be
// faked by centimetre-level pose noise on a moving platform:
//   - the lever arm t_cr is seen through omega_c x t_cr, blind along the rotation axis: the
//     rotation must turn about at least two axes. Measured as the RMS angular rate about the
//     second principal axis of omega_c (sqrt of the second eigenvalue of mean(omega omega^T));
//   - R_cr is seen by comparing velocity directions, blind about the velocity: the direction of
//     travel in the camera frame must vary. Measured as the second eigenvalue of the mean of
//     v_hat v_hat^T over the samples whose speed stands above the noise (a unit-trace spread:
//     0 for a fixed direction, 1/3 for directions all over the sphere).
// A car driving and turning on a plane has one rotation axis and travels along its nose: both are
// near 0. Handheld and agile motion have both well above the thresholds. The thresholds are
// deliberately low: this gate only tells a motion that cannot show the extrinsic from one that
// can; how well it does is the batch problem's identifiability.
#pragma once

#include <string>

#include "radcal/calib/camera_velocity.hpp"
#include "radcal/core/time.hpp"

namespace radcal::calib {

struct MotionExcitationOptions {
  /// Least RMS angular rate about the second principal rotation axis [rad/s] (0.05 = 2.9 deg/s).
  double min_second_axis_rate_radps = 0.05;
  /// Least second eigenvalue of the velocity-direction spread (0.01: directions ~6 deg apart).
  double min_direction_spread = 0.01;
  /// Samples slower than this fraction of the window's RMS speed carry no direction.
  double min_relative_speed = 0.2;
  /// Spacing of the samples along the window.
  Duration sample_spacing = std::chrono::milliseconds(50);
};

struct MotionExcitation {
  /// RMS angular rate about the three principal axes of omega_c, descending [rad/s].
  Eigen::Vector3d axis_rates_radps = Eigen::Vector3d::Zero();
  /// Eigenvalues of the velocity-direction spread, descending (sum 1 when any sample counted).
  Eigen::Vector3d direction_spread = Eigen::Vector3d::Zero();
  /// Unit vectors in the camera frame (sign arbitrary), zero when there was nothing to judge: the
  /// axis of the largest rotation rate, and the direction of travel most samples share. When one
  /// of the two conditions fails, these are the directions the window cannot show: the lever arm
  /// along principal_rotation_axis, the rotation about principal_travel_direction.
  Eigen::Vector3d principal_rotation_axis = Eigen::Vector3d::Zero();
  Eigen::Vector3d principal_travel_direction = Eigen::Vector3d::Zero();
  bool rotates_about_two_axes = false;
  bool direction_varies = false;
  /// What is missing, in words a technician can act on; empty when both hold.
  std::string description;

  bool Sufficient() const { return rotates_about_two_axes && direction_varies; }
};

MotionExcitation MeasureMotionExcitation(const CameraVelocity& camera,
                                         const MotionExcitationOptions& options = {});

}  // namespace radcal::calib
