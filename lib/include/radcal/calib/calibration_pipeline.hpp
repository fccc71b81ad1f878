// Calibrate: the whole offline calibration of one window, from raw radar frames and camera poses
// to extrinsic, time offset, scale and their uncertainty, with no initial guess.
//
// The batch problem (CalibrateBatch) is non-convex in R_cr and tau and needs a start inside its
// basin; a radar mounted facing backwards is far outside any default. So the pipeline runs in
// stages, each starting the next:
//   0. the Doppler noise of the recording (radar/doppler_noise_estimator.hpp), unless the options
//      fix it: every later stage separates static points from moving ones with a band of k sigma
//      and weights by the residual spread, so a sigma far from the truth biases them all;
//   1. per-frame radar ego-velocity (RANSAC on Doppler) and a smoothing spline of the camera poses;
//   2. the closed form of docs/conventions.md: linear in A = R_cr / s and b = t_cr / s on a grid of
//   tau, A
//      projected onto (1/s) SO(3), then refined (SolveClosedForm);
//   3. the batch problem from that start, with the tightly coupled residual by default;
//   4. when stage 3 is ok: the detections that are no static world point seen again from its
//      trajectory (multipath ghosts, moving objects; static_scene_check.hpp) are dropped, and the
//      batch solved again from stage 3's answer.
// Camera poses in several scale segments (monocular odometry after tracking losses): the closed
// form runs on the longest segment and gives R_cr, t_cr, tau and that segment's scale; each other
// segment's scale starts from a 1-D weighted least-squares fit of its camera velocity to the radar
// velocity with R_cr, t_cr and tau fixed (s v_c = R_cr v_r - omega_c x t_cr, linear in s alone,
// one chi^2 outlier pass); then the joint batch over all segments. Poses whose segments overlap in
// time or interleave fail before anything runs (camera_segment.hpp).
// A closed form that finds the window degenerate still starts stage 3 when the motion itself can
// show the extrinsic (motion_excitation.hpp): its thresholds judge the start, and slow translation
// under pose noise trips them where the batch problem does fine. A user-supplied guess replaces
// stage 2 (the closed form still runs, for the report). An extrinsic prior is a guess too when
// the window is degenerate: that is the vehicle case, where planar motion leaves the radar height
// unobservable and the prior fills it.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "radcal/calib/batch_calibration_options.hpp"
#include "radcal/calib/calibration_parameters.hpp"
#include "radcal/calib/calibration_result.hpp"
#include "radcal/calib/closed_form_options.hpp"
#include "radcal/calib/closed_form_result.hpp"
#include "radcal/calib/static_scene_check.hpp"
#include "radcal/core/radar_frame.hpp"
#include "radcal/core/stamped_pose.hpp"
#include "radcal/radar/doppler_noise_estimator.hpp"

namespace radcal::calib {

struct CalibrationOptions {
  /// The batch problem. Its `metric` and `time_offset_window_s` also govern the closed form, so
  /// the two stages always search the same space, and its `knot_spacing` the closed form's camera
  /// spline, so that both see the same trajectory.
  BatchCalibrationOptions batch;
  /// The closed form's own knobs (tau grid step, robust weights, degeneracy thresholds).
  ClosedFormOptions closed_form;
  /// Measure the Doppler noise (stage 0) and use it for batch.ego_velocity.doppler_sigma_mps, and
  /// the angle noise where the recording shows it for batch.ego_velocity.{azimuth,elevation}_sigma.
  /// False: use batch.ego_velocity's noise as given (a radar whose noise is known).
  /// When the recording cannot tell (too few moving frames), the given value is used and the
  /// report says why.
  bool estimate_doppler_noise = true;
  radar::DopplerNoiseOptions doppler_noise;
  /// Stage 4 (an ok stage 3 only): drop the detections that are no static world point seen again
  /// and solve again; `static_scene.enabled = false` ends the pipeline at stage 3.
  StaticSceneOptions static_scene;
  /// Optional start for the batch problem instead of the closed form.
  std::optional<CalibrationParameters> initial_guess;
  /// Called with a one-line message at each stage (for progress on a terminal); may be empty.
  std::function<void(std::string_view)> progress;

  bool IsValid(std::string* error) const;
};

/// Where the batch problem started.
enum class InitialGuessSource { kClosedForm, kUser, kPrior, kNone };

const char* ToString(InitialGuessSource source);

struct CalibrationReport {
  /// The answer: status ok / degenerate / failed, parameters, covariance, identifiability.
  CalibrationResult result;
  /// The closed-form stage, when it ran to an answer (also on a degenerate window).
  std::optional<ClosedFormResult> closed_form;
  /// Why the closed form gave no answer (too few frames, no camera spline, ...); empty otherwise.
  std::string closed_form_error;
  InitialGuessSource initial_guess_source = InitialGuessSource::kNone;
  CalibrationParameters initial_guess;
  /// The Doppler sigma every stage used [m/s], and the measurement it came from (empty when it
  /// was given, or when measuring failed: then doppler_noise_error says why).
  double doppler_sigma_mps = 0.0;
  /// The angle noise the batch corrected the Doppler residual for [rad]: measured in stage 0 where
  /// the recording shows it (doppler_noise), else batch.ego_velocity's.
  double azimuth_sigma_rad = 0.0;
  double elevation_sigma_rad = 0.0;
  std::optional<radar::DopplerNoiseEstimate> doppler_noise;
  std::string doppler_noise_error;
  /// Stage 4: what the static-scene check removed, or why it removed nothing; empty when it did
  /// not run (stage 3 not ok, or disabled).
  std::string static_scene_message;
  /// Stage 4 ran and refused: more of the checked detections than
  /// StaticSceneOptions::max_unsupported_fraction have no static world point, so the trajectory
  /// and calibration do not explain the radar's geometry (nothing was removed).
  bool static_scene_refused = false;
  /// Wall time of every stage together [s] (result.solver has the last batch's alone).
  double total_time_s = 0.0;
};

/// Never throws and never returns a number on bad input: malformed or too-short data give
/// status kFailed with a message naming the problem.
CalibrationReport Calibrate(const std::vector<RadarFrame>& radar_frames,
                            const std::vector<StampedPose>& camera_poses,
                            const CalibrationOptions& options);

}  // namespace radcal::calib
