// BatchCalibrationOptions: every setting of the batch spatiotemporal calibration, with its unit.
//
// The batch problem (batch_calibrator.hpp) fits an order-4 SO(3) x R^3 B-spline to the camera
// egomotion and solves, jointly with it, for R_cr, t_cr, tau and s. Its settings:
//   trajectory     knot spacing of the spline;
//   unknowns       the time-offset search window (tau is bounded to +-window), metric or free
//   scale; radar          which radar residual: the thesis' ego-velocity residual (eq. 5.31) or the
//   tightly
//                  coupled per-detection Doppler residual; their noise and robust losses;
//   camera         the pose noise that weights the rotation and position residuals (eq. 5.21-5.22),
//                  estimated from the data by default, and their robust losses;
//   prior          the optional Gaussian extrinsic prior of thesis eq. 5.59;
//   solver         iterations and threads;
//   gates          the identifiability threshold (identifiability.hpp).
// Camera noise values of 0 mean "estimate from the data", from the residuals of a pre-fit of the
// spline. The radar's noise is ego_velocity's, which the pipeline measures
// (calibration_pipeline.hpp).
#pragma once

#include <atomic>
#include <optional>
#include <string>

#include "radcal/calib/identifiability.hpp"
#include "radcal/core/time.hpp"
#include "radcal/geometry/se3.hpp"
#include "radcal/radar/ego_velocity_options.hpp"

namespace radcal::calib {

enum class RadarResidualKind {
  /// One 3-vector per radar frame: predicted minus estimated ego-velocity, whitened by the
  /// frame's covariance (thesis eq. 5.31).
  kEgoVelocity,
  /// Every detection of a frame: doppler_i + u_i . v_r(t + tau), Cauchy-robust, one residual block
  /// per frame so that the spline is evaluated once per frame.
  kDoppler,
};

/// "ego_velocity", "doppler".
const char* ToString(RadarResidualKind kind);

/// Thesis eq. 5.59: e = Log(T_cr^-1 T_cr_prior), weighted by sigma_t (translation, each axis) and
/// sigma_theta (rotation, each axis).
struct ExtrinsicPrior {
  geometry::SE3<double> T_cr;
  double translation_sigma_m = 0.1;
  double rotation_sigma_rad = 0.5235987755982988;  // 30 deg
  /// Directions that only the prior determines (unit vectors, camera frame): the solve does not
  /// rotate R_cr about hold_rotation_about nor move t_cr along hold_translation_along from the
  /// start, and the covariance gives them the prior's variance, uncorrelated with the rest
  /// (held_direction_manifold.hpp). The pipeline sets them from the motion (motion_excitation.hpp):
  /// the rotation about the only direction of travel, the lever arm along the only rotation axis.
  std::optional<Eigen::Vector3d> hold_rotation_about;
  std::optional<Eigen::Vector3d> hold_translation_along;
};

struct BatchCalibrationOptions {
  /// Spline knot spacing. 100 ms by measurement (bench/batch_calibration_bench.cpp, simulated
  /// handheld and agile motion with 30 Hz poses): at 50 ms the spline is flexible enough for the
  /// radar to trade the time offset against the trajectory (slow convergence of tau, errors of
  /// several of its sigma); 150-200 ms is as accurate on these motions and ~35 % faster, but
  /// leaves less margin for motion above ~2 Hz.
  Duration knot_spacing = std::chrono::milliseconds(100);
  /// tau is searched in [-window, window] [s]; every radar residual sees the control points that
  /// cover its stamp +- window, so the offset can move anywhere in it during the solve.
  double time_offset_window_s = 0.25;
  /// Metric camera egomotion: the scale is fixed to 1.
  bool metric = false;
  /// A radar frame whose camera time t + tau (tau of the start) lies between two camera poses
  /// more than this apart is not used [s]: there the trajectory is the smoothness prior's guess,
  /// and a residual on it would make the covariance count information the camera never gave (a
  /// board out of view, a tracker that paused). Regular gaps of a 10 Hz camera are far shorter.
  double max_camera_gap_s = 0.3;

  RadarResidualKind radar_residual = RadarResidualKind::kDoppler;
  /// Per-frame ego-velocity estimation (used by both residuals: the ego-velocity residual uses
  /// its estimate, the Doppler residual its inliers when doppler_use_inliers_only). Its noise is
  /// the radar's: ego_velocity.doppler_sigma_mps also whitens the Doppler residual, and its angle
  /// sigmas are what that residual is corrected for.
  radar::EgoVelocityOptions ego_velocity;
  /// Huber threshold of the ego-velocity residual, in whitened units.
  double ego_velocity_huber_sigmas = 3.0;
  /// Cauchy scale of the Doppler residual, in sigmas.
  double doppler_cauchy_sigmas = 2.0;
  /// Use only the inliers of each frame's ego-velocity fit (else every gated detection, and the
  /// robust loss alone handles outliers).
  bool doppler_use_inliers_only = true;

  /// Camera pose noise: rotation [rad], position [camera units]; 0: estimated from the residuals
  /// of a spline pre-fit (at least the floors below).
  double camera_rotation_sigma_rad = 0.0;
  double camera_position_sigma = 0.0;
  double camera_rotation_sigma_floor_rad = 1e-4;
  double camera_position_sigma_floor = 1e-4;
  /// Huber thresholds of the camera residuals, in sigmas.
  double camera_huber_sigmas = 3.0;

  std::optional<ExtrinsicPrior> prior;

  /// Solver iterations. 0 solves nothing: the covariance and identifiability are evaluated at the
  /// initial guess, which at the true values is the Cramer-Rao bound the benchmark compares with.
  int max_iterations = 50;
  int num_threads = 1;
  /// When set and true, the solve stops at its next iteration and the result is failed
  /// ("cancelled"): a daemon shutting down does not wait for a solve to converge. The pipeline
  /// (Calibrate) also checks it between its stages.
  const std::atomic<bool>* cancel_requested = nullptr;

  IdentifiabilityOptions identifiability;

  /// False with a message naming the first invalid field.
  bool IsValid(std::string* error) const;
};

}  // namespace radcal::calib
